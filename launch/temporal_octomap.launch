<launch>
  <!-- The temporal octomap: people clouds -> lifetime-stamped octree -> /projected_map; see docs/nodes/temporal_octomap.md.
       Every parameter is in the config (default config/temporal_octomap.yaml); the args below set
       the ones people change, each only when given. Topics are remappable. -->
  <arg name="config" default="$(find safety_pipeline)/config/temporal_octomap.yaml" doc="parameter YAML loaded first"/>
  <arg name="resolution" default="" doc="m, voxel edge and grid cell; empty: the config's value"/>
  <arg name="max_range" default="" doc="m from the sensor; farther points and ground are ignored; empty: the config's value"/>
  <arg name="lifetime" default="" doc="s, a node in the camera's view not re-observed within it is removed; empty: the config's value"/>
  <arg name="memory" default="" doc="s a node out of the camera's view is kept after its last observation (&gt;= lifetime; 0: the whole flight; = lifetime: expiry ignores the view; empty: the config's value, 120 s or lifetime if longer)"/>
  <arg name="memory_confirmation" default="" doc="occupancy a map node reaches before it is kept out of view (0.9: three scans); empty: the config's value"/>
  <arg name="footprint_height" default="" doc="m: a ground cell counts as looked at only when the column up to this height above it is in the image (a standing person there in view whole); empty: the config's value, 1.8"/>
  <arg name="ground_z" default="" doc="m, height of the ground plane the footprint lies on; empty: the config's value"/>
  <arg name="min_z" default="" doc="m, occupied voxels from this height ...; empty: the config's value"/>
  <arg name="max_z" default="" doc="m, ... to this one project as 100; empty: the config's value"/>
  <arg name="publish_rate" default="" doc="Hz, timer publishing the map (expiry shows without clouds); empty: the config's value"/>
  <arg name="max_publish_rate" default="" doc="Hz, at most this often on insertion; empty: the config's value"/>
  <arg name="frame_id" default="" doc="map frame; empty: the config's value"/>
  <arg name="max_points" default="" doc="a cloud with more points (or rows) is refused; empty: the config's value"/>
  <arg name="camera_convention" default="" doc="optical (z forward, x right, y down) | body (a camera link, x forward, y left, z up): the convention of the camera_info frame; empty: the config's value"/>
  <arg name="cloud" default="/PointCloud" doc="input PointCloud2 (float32 x, y, z), in the camera frame"/>
  <arg name="camera_info" default="/stereo/left/camera_info" doc="camera_info of the camera that saw the cloud"/>
  <arg name="projected_map" default="/projected_map"/>
  <arg name="markers" default="/occupied_cells_vis_array"/>
  <arg name="name" default="temporal_octomap"/>
  <arg name="output" default="screen"/>
  <arg name="rviz" default="false" doc="true: rviz with config/rviz/temporal_octomap.rviz"/>
  <node pkg="safety_pipeline" type="temporal_octomap" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="resolution" value="$(arg resolution)" if="$(eval arg('resolution') != '')"/>
    <param name="sensor_model/max_range" value="$(arg max_range)" if="$(eval arg('max_range') != '')"/>
    <param name="lifetime" value="$(arg lifetime)" if="$(eval arg('lifetime') != '')"/>
    <param name="memory" value="$(arg memory)" if="$(eval arg('memory') != '')"/>
    <param name="memory_confirmation" value="$(arg memory_confirmation)" if="$(eval arg('memory_confirmation') != '')"/>
    <param name="footprint_height" value="$(arg footprint_height)" if="$(eval arg('footprint_height') != '')"/>
    <param name="ground_z" value="$(arg ground_z)" if="$(eval arg('ground_z') != '')"/>
    <param name="occupancy_min_z" value="$(arg min_z)" if="$(eval arg('min_z') != '')"/>
    <param name="occupancy_max_z" value="$(arg max_z)" if="$(eval arg('max_z') != '')"/>
    <param name="publish_rate" value="$(arg publish_rate)" if="$(eval arg('publish_rate') != '')"/>
    <param name="max_publish_rate" value="$(arg max_publish_rate)" if="$(eval arg('max_publish_rate') != '')"/>
    <param name="frame_id" value="$(arg frame_id)" if="$(eval arg('frame_id') != '')"/>
    <param name="max_points" value="$(arg max_points)" if="$(eval arg('max_points') != '')"/>
    <param name="camera_convention" value="$(arg camera_convention)" if="$(eval arg('camera_convention') != '')"/>
    <remap from="PointCloud" to="$(arg cloud)"/>
    <remap from="stereo/left/camera_info" to="$(arg camera_info)"/>
    <remap from="projected_map" to="$(arg projected_map)"/>
    <remap from="occupied_cells_vis_array" to="$(arg markers)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="$(arg name)_rviz"
        args="-d $(find safety_pipeline)/config/rviz/temporal_octomap.rviz"/>
</launch>
