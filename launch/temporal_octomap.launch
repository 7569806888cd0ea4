<launch>
  <!-- The temporal octomap: people clouds -> lifetime-stamped octree -> /projected_map; see docs/nodes/temporal_octomap.md.
       Every tunable is an arg (the defaults are the node's); topics are remappable. -->
  <arg name="resolution" default="0.5" doc="m, voxel edge and grid cell"/>
  <arg name="sensor_model_hit" default="0.7" doc="hit probability, in (0.5, 1)"/>
  <arg name="sensor_model_miss" default="0.4" doc="miss probability, in (0, 0.5)"/>
  <arg name="sensor_model_min" default="0.12" doc="lower clamping probability, in (0, 0.5)"/>
  <arg name="sensor_model_max" default="0.97" doc="upper clamping probability, in (0.5, 1)"/>
  <arg name="occupancy_threshold" default="0.5" doc="probability from which a voxel is occupied"/>
  <arg name="max_range" default="30.0" doc="m from the sensor; farther points and ground are ignored"/>
  <arg name="lifetime" default="5.0" doc="s, a node in the camera's view not re-observed within it is removed"/>
  <arg name="memory" default="" doc="s a node out of the camera's view is kept after its last observation (&gt;= lifetime; 0: the whole flight; empty: = lifetime, expiry ignores the view)"/>
  <arg name="ground_z" default="0.0" doc="m, height of the ground plane the footprint lies on"/>
  <arg name="min_z" default="-1.0" doc="m, occupied voxels from this height ..."/>
  <arg name="max_z" default="3.0" doc="m, ... to this one project as 100"/>
  <arg name="publish_rate" default="2.0" doc="Hz, timer publishing the map (expiry shows without clouds)"/>
  <arg name="max_publish_rate" default="10.0" doc="Hz, at most this often on insertion"/>
  <arg name="transform_timeout" default="0.5" doc="s a cloud waits for its transform to frame_id"/>
  <arg name="frame_id" default="map" doc="map frame"/>
  <arg name="max_points" default="500000" doc="a cloud with more points (or rows) is refused"/>
  <arg name="max_stamp_lead" default="1.0" doc="s; a cloud stamped further ahead of now is refused (&lt; lifetime)"/>
  <arg name="max_stamp_age" default="10.0" doc="s; a cloud stamped further behind now is refused"/>
  <arg name="cloud" default="/PointCloud" doc="input PointCloud2 (float32 x, y, z), in the camera frame"/>
  <arg name="camera_info" default="/stereo/left/camera_info" doc="camera_info of the camera that saw the cloud"/>
  <arg name="projected_map" default="/projected_map"/>
  <arg name="markers" default="/occupied_cells_vis_array"/>
  <arg name="name" default="temporal_octomap"/>
  <arg name="output" default="screen"/>
  <arg name="rviz" default="false" doc="true: rviz with config/rviz/temporal_octomap.rviz"/>
  <node pkg="safety_pipeline" type="temporal_octomap" name="$(arg name)" output="$(arg output)">
    <param name="resolution" value="$(arg resolution)"/>
    <param name="sensor_model/hit" value="$(arg sensor_model_hit)"/>
    <param name="sensor_model/miss" value="$(arg sensor_model_miss)"/>
    <param name="sensor_model/min" value="$(arg sensor_model_min)"/>
    <param name="sensor_model/max" value="$(arg sensor_model_max)"/>
    <param name="occupancy_threshold" value="$(arg occupancy_threshold)"/>
    <param name="max_range" value="$(arg max_range)"/>
    <param name="lifetime" value="$(arg lifetime)"/>
    <param name="memory" value="$(arg memory)" if="$(eval arg('memory') != '')"/>
    <param name="ground_z" value="$(arg ground_z)"/>
    <param name="min_z" value="$(arg min_z)"/>
    <param name="max_z" value="$(arg max_z)"/>
    <param name="publish_rate" value="$(arg publish_rate)"/>
    <param name="max_publish_rate" value="$(arg max_publish_rate)"/>
    <param name="transform_timeout" value="$(arg transform_timeout)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="max_points" value="$(arg max_points)"/>
    <param name="max_stamp_lead" value="$(arg max_stamp_lead)"/>
    <param name="max_stamp_age" value="$(arg max_stamp_age)"/>
    <remap from="PointCloud" to="$(arg cloud)"/>
    <remap from="stereo/left/camera_info" to="$(arg camera_info)"/>
    <remap from="projected_map" to="$(arg projected_map)"/>
    <remap from="occupied_cells_vis_array" to="$(arg markers)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="$(arg name)_rviz"
        args="-d $(find safety_pipeline)/config/rviz/temporal_octomap.rviz"/>
</launch>
