<launch>
  <!-- The embedded simulator end to end (README: vehicle_emulator, mavros_bridge, mission_driver):
       sim_world (crowd, stereo camera, /clock), the vehicle emulator, the MAVROS bridge, the
       mission driver and, with pipeline:=true, the pipeline nodes (each also by its own arg). -->
  <arg name="world" default="true" doc="bring up sim_world (false: no camera, no /clock, wall time)"/>
  <arg name="scenario" default="$(find safety_pipeline)/config/scenarios/small_crowd.yaml"
       doc="scenario YAML or Gazebo SDF world (world and mission)"/>
  <arg name="use_sim_time" default="$(arg world)" doc="every node on sim_world's /clock"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second"/>
  <arg name="mission" default="true" doc="run the mission driver"/>
  <arg name="pipeline" default="false" doc="bring up the pipeline nodes (point cloud generator, temporal octomap, landing commander)"/>
  <arg name="point_cloud_generator" default="$(arg pipeline)"/>
  <arg name="landing_commander" default="$(arg pipeline)"/>
  <arg name="temporal_octomap" default="$(arg pipeline)"/>
  <arg name="engage_on_offboard" default="false" doc="commander engaged by the switch to OFFBOARD (mission engage: offboard)"/>
  <arg name="approach_altitude" default="10.0" doc="m, the commander's approach height"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="" doc="an rviz config file (empty: rviz's default view)"/>
  <arg name="gcs_port" default="14540"/>
  <arg name="vehicle_port" default="14557"/>
  <arg name="emulator_rate" default="50.0"/>
  <arg name="output" default="screen"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <include if="$(arg world)" file="$(find safety_pipeline)/launch/sim_world.launch">
    <arg name="world" value="$(arg scenario)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include file="$(find safety_pipeline)/launch/vehicle.launch">
    <arg name="gcs_port" value="$(arg gcs_port)"/>
    <arg name="vehicle_port" value="$(arg vehicle_port)"/>
    <arg name="rate" value="$(arg emulator_rate)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <node if="$(arg mission)" pkg="safety_pipeline" type="mission_driver" name="mission_driver" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/mission_driver.yaml"/>
    <param name="scenario" value="$(arg scenario)"/>
  </node>
  <include if="$(arg landing_commander)" file="$(find safety_pipeline)/launch/landing_commander.launch">
    <arg name="engage_on_offboard" value="$(arg engage_on_offboard)"/>
    <arg name="approach_altitude" value="$(arg approach_altitude)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(arg point_cloud_generator)" file="$(find safety_pipeline)/launch/point_cloud_generator.launch">
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(arg temporal_octomap)" file="$(find safety_pipeline)/launch/temporal_octomap.launch">
    <arg name="output" value="$(arg output)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="$(eval ('-d ' + arg('rviz_config')) if arg('rviz_config') else '')"/>
</launch>
