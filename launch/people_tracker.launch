<launch>
  <!-- The people tracker: constant-velocity Kalman tracks of the point cloud generator's people,
       in the map frame; see docs/nodes/people_tracker.md. Every parameter is in the config
       (default config/people_tracker.yaml); topics are remappable. -->
  <arg name="config" default="$(find safety_pipeline)/config/people_tracker.yaml" doc="parameter YAML loaded first"/>
  <arg name="frame_id" default="" doc="frame of the tracks; empty: the config's value"/>
  <arg name="camera_convention" default="" doc="optical (z forward, x right, y down) | body (a camera link, x forward, y left, z up): the convention of the camera_info frame; empty: the config's value"/>
  <arg name="cloud" default="/PointCloud" doc="input PointCloud2 (x, y, z) of the people"/>
  <arg name="camera_info" default="/stereo/left/camera_info" doc="input CameraInfo of the camera the clouds come from (its view)"/>
  <arg name="name" default="people_tracker"/>
  <arg name="output" default="screen"/>
  <node pkg="safety_pipeline" type="people_tracker" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="frame_id" value="$(arg frame_id)" if="$(eval arg('frame_id') != '')"/>
    <param name="camera_convention" value="$(arg camera_convention)" if="$(eval arg('camera_convention') != '')"/>
    <remap from="PointCloud" to="$(arg cloud)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
  </node>
</launch>
