<launch>
  <!-- One simulated landing mission with the whole pipeline and its measurement (docs/simulator.md: make demo,
       run_scenarios): sim.launch (sim_world, vehicle_emulator, mavros_bridge, mission_driver and
       safety_pipeline.launch's flight pipeline), the evaluator and the mission monitor, which ends
       the mission (touchdown + linger, or max_duration of sim time) and takes the launch down with it. -->
  <arg name="scenario" default="$(find safety_pipeline)/config/scenarios/sp2.yaml" doc="scenario YAML or Gazebo SDF world"/>
  <arg name="real_time_factor" default="" doc="sim seconds per wall second (at most); empty: the config's value"/>
  <arg name="safety_dist" default="2.0" doc="m, the commander's safety radius, also the evaluator's and the intrusion's"/>
  <arg name="safety_mode" default="kernel" doc="the commander's safety element, also the evaluator's ground truth: kernel (square) | clearance (disc)"/>
  <arg name="approach_altitude" default="" doc="m, the commander's approach height; empty: the config's value"/>
  <arg name="map_timeout" default="" doc="s without a map before the commander holds; empty: the config's value"/>
  <arg name="selection" default="" doc="the commander's target selection: nearest | score; empty: score with prediction, nearest (the paper's rule) with the paper's method"/>
  <arg name="selection_margin" default="" doc="m beyond safety_dist the commander's new targets must be free (hysteresis); empty: the config's value"/>
  <arg name="octomap_lifetime" default="" doc="s a map node in the camera's view lives without a new observation; empty: the config's value"/>
  <arg name="octomap_memory" default="" doc="s a map node out of view is kept (&gt;= octomap_lifetime; 0: the whole flight; empty: the config's value, 120 s or octomap_lifetime if longer)"/>
  <arg name="trail_memory" default="" doc="s the trail of a person seen walking stays out of the choice of targets while a candidate is left off the trails (predict); 0: no trails; empty: the config's value, 60"/>
  <arg name="octomap_memory_confirmation" default="" doc="occupancy a map node reaches before it is kept out of view (0.9: three scans); empty: the config's value"/>
  <arg name="octomap_footprint_height" default="" doc="m: a ground cell counts as looked at only when the column up to this height above it is in the image (a standing person there in view whole); empty: the config's value, 1.8"/>
  <arg name="detector_threads" default="" doc="the detector's CPU threads; empty: the config's value"/>
  <arg name="predict" default="true" doc="true: people_tracker runs and the commander avoids the people's predicted paths (recommended) / false: the paper's commander (reproduction mode)"/>
  <arg name="summary_path" default="evaluation_summary.json" doc="the evaluator's summary JSON (relative to ROS_HOME)"/>
  <arg name="monitor_path" default="" doc="the mission monitor's summary JSON (relative to ROS_HOME); empty: the config's value"/>
  <arg name="max_duration" default="" doc="s of sim time after which the mission ends (timeout); empty: the config's value"/>
  <arg name="linger" default="" doc="s of sim time after touchdown before the mission ends; empty: the config's value"/>
  <arg name="intruder" default="" doc="walker sent onto the active target; empty: the config's value (none)"/>
  <arg name="intrude_on" default="" doc="commander state that sends the intruder: APPROACH | DESCEND; empty: the config's value"/>
  <arg name="intrude_timing" default="" doc="now: the intruder walks at its own speed | touchdown: at the speed that brings it onto the target as the vehicle touches down; empty: the config's value"/>
  <arg name="paced_walker" default="" doc="walker whose speed the monitor sets so it reaches paced_goal as the vehicle touches down; empty: the config's value (none)"/>
  <arg name="paced_goal" default="" doc="[x, y] the paced walker walks to; empty: the config's value"/>
  <arg name="fault" default="" doc="injected fault: empty (the config's value: none) | stop_map (the map node killed at the first descent) | freeze_bridge (the bridge stopped at the first approach) | kill_detector (the point cloud generator killed when the commander engages; it respawns)"/>
  <arg name="freeze_duration" default="" doc="s the bridge stays stopped (fault freeze_bridge); empty: the config's value"/>
  <arg name="gcs_port" default="14540" doc="UDP port of the bridge (one per concurrent mission)"/>
  <arg name="vehicle_port" default="14557" doc="UDP port of the emulator (one per concurrent mission)"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find safety_pipeline)/config/rviz/pipeline.rviz"/>
  <arg name="output" default="log"/>

  <include file="$(find safety_pipeline)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="pipeline" value="true"/>
    <arg name="method" value="$(eval 'predict' if predict else 'paper')"/>
    <arg name="safety_dist" value="$(arg safety_dist)"/>
    <arg name="safety_mode" value="$(arg safety_mode)"/>
    <arg name="approach_altitude" value="$(arg approach_altitude)"/>
    <arg name="map_timeout" value="$(arg map_timeout)"/>
    <arg name="selection" value="$(arg selection)"/>
    <arg name="selection_margin" value="$(arg selection_margin)"/>
    <arg name="octomap_lifetime" value="$(arg octomap_lifetime)"/>
    <arg name="octomap_memory" value="$(arg octomap_memory)"/>
    <arg name="trail_memory" value="$(arg trail_memory)"/>
    <arg name="octomap_memory_confirmation" value="$(arg octomap_memory_confirmation)"/>
    <arg name="octomap_footprint_height" value="$(arg octomap_footprint_height)"/>
    <arg name="detector_threads" value="$(arg detector_threads)"/>
    <arg name="engage_on_offboard" value="false"/>
    <arg name="gcs_port" value="$(arg gcs_port)"/>
    <arg name="vehicle_port" value="$(arg vehicle_port)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include file="$(find safety_pipeline)/launch/evaluator.launch">
    <arg name="safety_radius" value="$(arg safety_dist)"/>
    <arg name="safety_mode" value="$(arg safety_mode)"/>
    <arg name="summary_path" value="$(arg summary_path)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <node pkg="safety_pipeline" type="mission_monitor" name="mission_monitor" output="$(arg output)" required="true">
    <rosparam command="load" file="$(find safety_pipeline)/config/mission_monitor.yaml"/>
    <param name="summary_path" type="str" value="$(arg monitor_path)" if="$(eval arg('monitor_path') != '')"/>
    <param name="max_duration" value="$(arg max_duration)" if="$(eval arg('max_duration') != '')"/>
    <param name="linger" value="$(arg linger)" if="$(eval arg('linger') != '')"/>
    <param name="intruder" type="str" value="$(arg intruder)" if="$(eval arg('intruder') != '')"/>
    <param name="intrude_on" value="$(arg intrude_on)" if="$(eval arg('intrude_on') != '')"/>
    <param name="intrude_timing" value="$(arg intrude_timing)" if="$(eval arg('intrude_timing') != '')"/>
    <param name="paced_walker" type="str" value="$(arg paced_walker)" if="$(eval arg('paced_walker') != '')"/>
    <rosparam param="paced_goal" subst_value="true" if="$(eval arg('paced_goal') != '')">$(arg paced_goal)</rosparam>
    <param name="safety_radius" value="$(arg safety_dist)"/>
    <param name="fault" type="str" value="$(arg fault)" if="$(eval arg('fault') != '')"/>
    <param name="freeze_duration" value="$(arg freeze_duration)" if="$(eval arg('freeze_duration') != '')"/>
  </node>
</launch>
