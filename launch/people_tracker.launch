<launch>
  <!-- The people tracker: constant-velocity Kalman tracks of the point cloud generator's people,
       in the map frame; see docs/nodes/people_tracker.md. Every tunable is an arg (defaults = config/people_tracker.yaml). -->
  <arg name="min_hits" default="4" doc="consecutive detections that confirm a track"/>
  <arg name="max_age" default="3.0" doc="s without a detection before a track is deleted"/>
  <arg name="gate" default="3.5" doc="Mahalanobis distance (sigmas) beyond which a detection cannot join a track"/>
  <arg name="merge_radius" default="0.5" doc="m, detections (and tracks) closer than this are one person"/>
  <arg name="process_noise" default="0.4" doc="m/s^2, std of the white acceleration"/>
  <arg name="measurement_noise" default="0.2" doc="m, std of a detection's position"/>
  <arg name="initial_velocity_std" default="1.5" doc="m/s, velocity std of a new track"/>
  <arg name="max_position_std" default="2.0" doc="m, cap of a track's position std"/>
  <arg name="max_velocity_std" default="2.0" doc="m/s, cap of a track's velocity std"/>
  <arg name="max_coast" default="15.0" doc="s an unseen confirmed track out of the camera's view is kept (>= max_age)"/>
  <arg name="view_margin" default="2.0" doc="m (on the ground), the image's border band: detections there count with border_noise; a track counts as in view 2 x this inside"/>
  <arg name="border_noise" default="1.0" doc="m, std of a detection in the border band (a person cut by the border)"/>
  <arg name="frame_id" default="map" doc="frame of the tracks"/>
  <arg name="tf_timeout" default="0.1" doc="s to wait for the cloud's transform"/>
  <arg name="max_points" default="1000" doc="a cloud with more points (or rows) is refused"/>
  <arg name="max_stamp_lead" default="1.0" doc="s; a cloud stamped further ahead of now is refused"/>
  <arg name="max_stamp_age" default="10.0" doc="s; a cloud stamped further behind now is refused"/>
  <arg name="cloud" default="/PointCloud" doc="input PointCloud2 (x, y, z) of the people"/>
  <arg name="camera_info" default="/stereo/left/camera_info" doc="input CameraInfo of the camera the clouds come from (its view)"/>
  <arg name="name" default="people_tracker"/>
  <arg name="output" default="screen"/>
  <node pkg="safety_pipeline" type="people_tracker" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/people_tracker.yaml"/>
    <param name="min_hits" value="$(arg min_hits)"/>
    <param name="max_age" value="$(arg max_age)"/>
    <param name="gate" value="$(arg gate)"/>
    <param name="merge_radius" value="$(arg merge_radius)"/>
    <param name="process_noise" value="$(arg process_noise)"/>
    <param name="measurement_noise" value="$(arg measurement_noise)"/>
    <param name="initial_velocity_std" value="$(arg initial_velocity_std)"/>
    <param name="max_position_std" value="$(arg max_position_std)"/>
    <param name="max_velocity_std" value="$(arg max_velocity_std)"/>
    <param name="max_coast" value="$(arg max_coast)"/>
    <param name="view_margin" value="$(arg view_margin)"/>
    <param name="border_noise" value="$(arg border_noise)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="tf_timeout" value="$(arg tf_timeout)"/>
    <param name="max_points" value="$(arg max_points)"/>
    <param name="max_stamp_lead" value="$(arg max_stamp_lead)"/>
    <param name="max_stamp_age" value="$(arg max_stamp_age)"/>
    <remap from="PointCloud" to="$(arg cloud)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
  </node>
</launch>
