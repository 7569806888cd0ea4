<launch>
  <!-- The evaluator: the mission against ground truth (IoU, valid landing points, distance to the
       nearest person, touchdown, success) and the summary JSON; see docs/nodes/evaluator.md. Every tunable is an arg
       (defaults = config/evaluator.yaml); topics are remappable. -->
  <arg name="safety_radius" default="2.0" doc="m, ground-truth inflation around each person and the success rule"/>
  <arg name="safety_mode" default="kernel" doc="ground-truth inflation element, the landing commander's: kernel (square) | clearance (disc)"/>
  <arg name="publish_rate" default="10.0" doc="Hz of ~stats (ROS time)"/>
  <arg name="summary_path" default="evaluation_summary.json" doc="summary JSON (relative to ROS_HOME); empty: none"/>
  <arg name="frame_id" default="map" doc="frame of people, pose, grids and targets"/>
  <arg name="sync_slop" default="0.1" doc="s, largest stamp difference of an occupancy_output and its targets"/>
  <arg name="gazebo_prefixes" default="[actor, Nurse]" doc="gazebo/model_states names that are people"/>
  <arg name="world_offset" default="[0.0, 0.0, 0.0]" doc="m, [x, y, z] of the map origin (the vehicle's spawn point) in Gazebo's world frame, subtracted from model states"/>
  <arg name="ground_truth_size" default="300.0" doc="m, side of the published ground-truth grid, centred on the map origin; 0: the evaluated grid's own cells"/>
  <arg name="max_cells" default="4000000" doc="cell budget of one grid (and of the safety element); a larger one is dropped"/>
  <arg name="max_stamp_lead" default="0.5" doc="s, messages stamped further ahead of now are dropped"/>
  <arg name="max_stamp_age" default="300.0" doc="s, messages stamped longer ago are dropped"/>
  <arg name="people" default="/sim/people" doc="ground-truth people (safety_pipeline/People)"/>
  <arg name="model_states" default="/gazebo/model_states" doc="Gazebo's model states (gazebo_msgs/ModelStates)"/>
  <arg name="ground_truth_grid" default="/Ground_Truth_Occupancy_Grid" doc="the published ground truth (OccupancyGrid, the authors' topic)"/>
  <arg name="occupancy_output" default="/occupancy_output" doc="the landing commander's grid"/>
  <arg name="targets" default="/Debug_Landing_Targets" doc="the landing commander's targets"/>
  <arg name="mavros" default="/mavros" doc="MAVROS namespace"/>
  <arg name="name" default="evaluator"/>
  <arg name="output" default="screen"/>
  <node pkg="safety_pipeline" type="evaluator" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/evaluator.yaml"/>
    <param name="safety_radius" value="$(arg safety_radius)"/>
    <param name="safety_mode" value="$(arg safety_mode)"/>
    <param name="publish_rate" value="$(arg publish_rate)"/>
    <param name="summary_path" type="str" value="$(arg summary_path)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="sync_slop" value="$(arg sync_slop)"/>
    <rosparam param="gazebo_prefixes" subst_value="true">$(arg gazebo_prefixes)</rosparam>
    <rosparam param="world_offset" subst_value="true">$(arg world_offset)</rosparam>
    <param name="ground_truth_size" value="$(arg ground_truth_size)"/>
    <param name="max_cells" value="$(arg max_cells)"/>
    <param name="max_stamp_lead" value="$(arg max_stamp_lead)"/>
    <param name="max_stamp_age" value="$(arg max_stamp_age)"/>
    <remap from="sim/people" to="$(arg people)"/>
    <remap from="gazebo/model_states" to="$(arg model_states)"/>
    <remap from="Ground_Truth_Occupancy_Grid" to="$(arg ground_truth_grid)"/>
    <remap from="occupancy_output" to="$(arg occupancy_output)"/>
    <remap from="Debug_Landing_Targets" to="$(arg targets)"/>
    <remap from="mavros/local_position/pose" to="$(arg mavros)/local_position/pose"/>
    <remap from="mavros/extended_state" to="$(arg mavros)/extended_state"/>
    <remap from="mavros/state" to="$(arg mavros)/state"/>
  </node>
</launch>
