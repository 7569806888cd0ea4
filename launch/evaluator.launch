<launch>
  <!-- The evaluator: the mission against ground truth (IoU, valid landing points, distance to the
       nearest person, touchdown, success) and the summary JSON; see docs/nodes/evaluator.md. Every
       parameter is in the config (default config/evaluator.yaml); the args below set the ones
       people change, each only when given. Topics are remappable. -->
  <arg name="config" default="$(find safety_pipeline)/config/evaluator.yaml" doc="parameter YAML loaded first"/>
  <arg name="safety_radius" default="" doc="m, ground-truth inflation around each person and the success rule; empty: the config's value"/>
  <arg name="safety_mode" default="" doc="ground-truth inflation element, the landing commander's: kernel (square) | clearance (disc); empty: the config's value"/>
  <arg name="publish_rate" default="" doc="Hz of ~stats (ROS time); empty: the config's value"/>
  <!-- summary_path is always set: its empty value means no summary -->
  <arg name="summary_path" default="evaluation_summary.json" doc="summary JSON (relative to ROS_HOME); empty: none"/>
  <arg name="frame_id" default="" doc="frame of people, pose, grids and targets; empty: the config's value"/>
  <arg name="world_offset" default="" doc="m, [x, y, z] of the map origin (the vehicle's spawn point) in Gazebo's world frame, subtracted from model states; empty: the config's value"/>
  <arg name="max_cells" default="" doc="cell budget of one grid (and of the safety element); a larger one is dropped; empty: the config's value"/>
  <arg name="people" default="/sim/people" doc="ground-truth people (safety_pipeline/People)"/>
  <arg name="model_states" default="/gazebo/model_states" doc="Gazebo's model states (gazebo_msgs/ModelStates)"/>
  <arg name="ground_truth_grid" default="/Ground_Truth_Occupancy_Grid" doc="the published ground truth (OccupancyGrid, the authors' topic)"/>
  <arg name="occupancy_output" default="/occupancy_output" doc="the landing commander's grid"/>
  <arg name="targets" default="/Debug_Landing_Targets" doc="the landing commander's targets"/>
  <arg name="mavros" default="/mavros" doc="MAVROS namespace"/>
  <arg name="name" default="evaluator"/>
  <arg name="output" default="screen"/>
  <node pkg="safety_pipeline" type="evaluator" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="safety_radius" value="$(arg safety_radius)" if="$(eval arg('safety_radius') != '')"/>
    <param name="safety_mode" value="$(arg safety_mode)" if="$(eval arg('safety_mode') != '')"/>
    <param name="publish_rate" value="$(arg publish_rate)" if="$(eval arg('publish_rate') != '')"/>
    <param name="summary_path" type="str" value="$(arg summary_path)"/>
    <param name="frame_id" value="$(arg frame_id)" if="$(eval arg('frame_id') != '')"/>
    <rosparam param="world_offset" subst_value="true" if="$(eval arg('world_offset') != '')">$(arg world_offset)</rosparam>
    <param name="max_cells" value="$(arg max_cells)" if="$(eval arg('max_cells') != '')"/>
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
