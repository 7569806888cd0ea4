<launch>
  <!-- The embedded simulator end to end (docs/simulator.md):
       sim_world (crowd, stereo camera, /clock), the vehicle emulator, the MAVROS bridge, the
       mission driver and, with pipeline:=true, the flight pipeline of safety_pipeline.launch
       (each pipeline node also by its own arg). -->
  <arg name="world" default="true" doc="bring up sim_world (false: no camera, no /clock, wall time)"/>
  <arg name="scenario" default="$(find safety_pipeline)/config/scenarios/small_crowd.yaml"
       doc="scenario YAML or Gazebo SDF world (world and mission)"/>
  <arg name="use_sim_time" default="$(arg world)" doc="every node on sim_world's /clock (false leaves /use_sim_time alone)"/>
  <arg name="real_time_factor" default="" doc="sim seconds per wall second; empty: the config's value"/>
  <arg name="mission" default="true" doc="run the mission driver"/>
  <arg name="emulator" default="true" doc="run the vehicle emulator (false: a PX4 SITL or vehicle on the bridge's link)"/>
  <arg name="bridge" default="true" doc="run mavros_bridge as /mavros (false: a real MAVROS provides it)"/>
  <arg name="pipeline" default="false" doc="bring up the pipeline nodes (point cloud generator, temporal octomap, landing commander)"/>
  <arg name="point_cloud_generator" default="$(arg pipeline)"/>
  <arg name="landing_commander" default="$(arg pipeline)"/>
  <arg name="temporal_octomap" default="$(arg pipeline)"/>
  <arg name="method" default="predict" doc="the commander's method: predict (people_tracker + predicted paths, recommended) | paper (reproduction mode)"/>
  <arg name="engage_on_offboard" default="false" doc="commander engaged by the switch to OFFBOARD (mission engage: offboard)"/>
  <arg name="approach_altitude" default="" doc="m, the commander's approach height; empty: the config's value"/>
  <arg name="safety_dist" default="2.0" doc="m, the commander's safety radius"/>
  <arg name="safety_mode" default="kernel" doc="the commander's safety element: kernel | clearance"/>
  <arg name="map_timeout" default="" doc="s without a map before the commander holds; empty: the config's value"/>
  <arg name="selection" default="" doc="the commander's target selection: nearest | score; empty: score with prediction, nearest (the paper's rule) with the paper's method"/>
  <arg name="selection_margin" default="" doc="m beyond safety_dist new targets must be free; empty: the config's value"/>
  <arg name="octomap_lifetime" default="" doc="s a map node in the camera's view lives without a new observation; empty: the config's value"/>
  <arg name="octomap_memory" default="" doc="s a map node out of view is kept (&gt;= octomap_lifetime; 0: the whole flight; empty: the config's value, 120 s or octomap_lifetime if longer)"/>
  <arg name="trail_memory" default="" doc="s the trail of a person seen walking stays out of the choice of targets while a candidate is left off the trails (predict); 0: no trails; empty: the config's value, 60"/>
  <arg name="octomap_memory_confirmation" default="" doc="occupancy a map node reaches before it is kept out of view (0.9: three scans); empty: the config's value"/>
  <arg name="octomap_footprint_height" default="" doc="m: a ground cell counts as looked at only when the column up to this height above it is in the image (a standing person there in view whole); empty: the config's value, 1.8"/>
  <arg name="detector_threads" default="" doc="the detector's CPU threads; empty: the config's value"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="" doc="an rviz config file (empty: rviz's default view)"/>
  <arg name="gcs_port" default="14540"/>
  <arg name="vehicle_port" default="14557"/>
  <arg name="fcu_url" default="udp://:$(arg gcs_port)@127.0.0.1:$(arg vehicle_port)" doc="the bridge's link, MAVROS syntax"/>
  <arg name="emulator_rate" default="" doc="emulator steps per second of ROS time; empty: the config's value"/>
  <arg name="output" default="screen"/>

  <param if="$(arg use_sim_time)" name="/use_sim_time" value="true"/>
  <include if="$(arg world)" file="$(find safety_pipeline)/launch/sim_world.launch">
    <arg name="world" value="$(arg scenario)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include file="$(find safety_pipeline)/launch/vehicle.launch">
    <arg name="emulator" value="$(arg emulator)"/>
    <arg name="bridge" value="$(arg bridge)"/>
    <arg name="gcs_port" value="$(arg gcs_port)"/>
    <arg name="vehicle_port" value="$(arg vehicle_port)"/>
    <arg name="fcu_url" value="$(arg fcu_url)"/>
    <arg name="rate" value="$(arg emulator_rate)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <node if="$(arg mission)" pkg="safety_pipeline" type="mission_driver" name="mission_driver" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/mission_driver.yaml"/>
    <param name="scenario" value="$(arg scenario)"/>
  </node>
  <!-- sim_world publishes the camera mount and the bridge map -> base_link: the pipeline adds neither -->
  <include file="$(find safety_pipeline)/launch/safety_pipeline.launch">
    <arg name="point_cloud_generator" value="$(arg point_cloud_generator)"/>
    <arg name="temporal_octomap" value="$(arg temporal_octomap)"/>
    <arg name="landing_commander" value="$(arg landing_commander)"/>
    <arg name="pose_tf" value="false"/>
    <arg name="publish_camera_tf" value="false"/>
    <arg name="method" value="$(arg method)"/>
    <arg name="engage_on_offboard" value="$(arg engage_on_offboard)"/>
    <arg name="approach_altitude" value="$(arg approach_altitude)"/>
    <arg name="safety_dist" value="$(arg safety_dist)"/>
    <arg name="safety_mode" value="$(arg safety_mode)"/>
    <arg name="map_timeout" value="$(arg map_timeout)"/>
    <arg name="selection" value="$(arg selection)"/>
    <arg name="selection_margin" value="$(arg selection_margin)"/>
    <arg name="octomap_lifetime" value="$(arg octomap_lifetime)"/>
    <arg name="octomap_memory" value="$(arg octomap_memory)"/>
    <arg name="trail_memory" value="$(arg trail_memory)"/>
    <arg name="octomap_memory_confirmation" value="$(arg octomap_memory_confirmation)"/>
    <arg name="octomap_footprint_height" value="$(arg octomap_footprint_height)"/>
    <arg name="detector_threads" value="$(arg detector_threads)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="$(eval ('-d ' + arg('rviz_config')) if arg('rviz_config') else '')"/>
</launch>
