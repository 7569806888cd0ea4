<launch>
  <!-- The point cloud generator: person detector on both stereo images, matching, triangulation (docs/nodes/point_cloud_generator.md).
       Every tunable is an arg (defaults = config/point_cloud_generator.yaml); topics are remappable. -->
  <arg name="backend" default="" doc="empty: chosen from the weights file (.onnx: onnx, .pt: builtin or ultralytics) | builtin (trained here) | onnx (YOLOv8/YOLOv5 ONNX export) | ultralytics (YOLOv8 .pt); a backend named must fit the file"/>
  <arg name="weights" default="" doc="weights file (empty: the builtin models/person_detector.pt)"/>
  <arg name="confidence" default="0.3" doc="detection score threshold"/>
  <arg name="iou_thresh" default="0.5" doc="NMS IoU"/>
  <arg name="max_detections" default="300" doc="boxes per image"/>
  <arg name="img_size" default="640" doc="longest side fed to the network (multiple of 32)"/>
  <arg name="device" default="cpu" doc="cpu | cuda (a GPU index such as 0 is read as cuda, deprecated)"/>
  <arg name="half" default="false" doc="float16 inference (cuda only)"/>
  <arg name="classes" default="[0]" doc="class ids kept by the YOLOv8 backends; [] keeps all"/>
  <arg name="threads" default="2" doc="torch CPU threads (0: torch's default)"/>
  <arg name="max_stereo_skew" default="0.02" doc="s, left/right stamps further apart are not matched"/>
  <arg name="row_tolerance" default="5.0" doc="px, epipolar tolerance"/>
  <arg name="min_range" default="1.0" doc="m, nearest plausible depth"/>
  <arg name="max_range" default="60.0" doc="m, farthest plausible depth"/>
  <arg name="size_weight" default="1.0" doc="matching cost weight of the box size ratio"/>
  <arg name="appearance_weight" default="1.0" doc="matching cost weight of the colour difference"/>
  <arg name="refine_search" default="6.0" doc="px, sub-pixel disparity search window"/>
  <arg name="ground_fallback" default="true" doc="place unmatched detections on the ground plane through tf"/>
  <arg name="fallback_height" default="0.85" doc="m above the ground plane for fallback points"/>
  <arg name="ground_frame" default="map" doc="frame whose z = ground_z plane is the ground"/>
  <arg name="ground_z" default="0.0" doc="m, height of the ground in ground_frame"/>
  <arg name="point_heights" default="[-1.0, 3.0]" doc="m above the ground: triangulated points outside are implausible"/>
  <arg name="publish_image" default="false" doc="annotated left image on ~image"/>
  <arg name="queue_size" default="5" doc="images per side waiting for their partner"/>
  <arg name="camera_convention" default="optical" doc="optical (z forward, x right, y down) | body (x forward, y left, z up): the images' frame"/>
  <arg name="max_stamp_lead" default="1.0" doc="s, images stamped further ahead of now are dropped"/>
  <arg name="max_stamp_age" default="30.0" doc="s, images stamped further behind now are dropped"/>
  <arg name="stereo" default="/stereo" doc="namespace of the default left/right image_raw and camera_info topics"/>
  <arg name="left_image" default="$(arg stereo)/left/image_raw" doc="left rectified image (sensor_msgs/Image)"/>
  <arg name="right_image" default="$(arg stereo)/right/image_raw" doc="right rectified image"/>
  <arg name="left_info" default="$(arg stereo)/left/camera_info" doc="left camera_info"/>
  <arg name="right_info" default="$(arg stereo)/right/camera_info" doc="right camera_info"/>
  <arg name="cloud" default="/PointCloud" doc="output PointCloud2"/>
  <arg name="name" default="point_cloud_generator"/>
  <arg name="output" default="screen"/>
  <arg name="respawn" default="true" doc="restart the node when it dies (a mission survives a detector crash)"/>
  <arg name="respawn_delay" default="2.0" doc="s before a respawn"/>
  <node pkg="safety_pipeline" type="point_cloud_generator" name="$(arg name)" output="$(arg output)"
        respawn="$(arg respawn)" respawn_delay="$(arg respawn_delay)">
    <rosparam command="load" file="$(find safety_pipeline)/config/point_cloud_generator.yaml"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="weights" value="$(arg weights)"/>
    <param name="confidence" value="$(arg confidence)"/>
    <param name="iou_thresh" value="$(arg iou_thresh)"/>
    <param name="max_detections" value="$(arg max_detections)"/>
    <param name="img_size" value="$(arg img_size)"/>
    <param name="device" value="$(arg device)"/>
    <param name="half" value="$(arg half)"/>
    <rosparam param="classes" subst_value="true">$(arg classes)</rosparam>
    <param name="threads" value="$(arg threads)"/>
    <param name="max_stereo_skew" value="$(arg max_stereo_skew)"/>
    <param name="row_tolerance" value="$(arg row_tolerance)"/>
    <param name="min_range" value="$(arg min_range)"/>
    <param name="max_range" value="$(arg max_range)"/>
    <param name="size_weight" value="$(arg size_weight)"/>
    <param name="appearance_weight" value="$(arg appearance_weight)"/>
    <param name="refine_search" value="$(arg refine_search)"/>
    <param name="ground_fallback" value="$(arg ground_fallback)"/>
    <param name="fallback_height" value="$(arg fallback_height)"/>
    <param name="ground_frame" value="$(arg ground_frame)"/>
    <param name="ground_z" value="$(arg ground_z)"/>
    <rosparam param="point_heights" subst_value="true">$(arg point_heights)</rosparam>
    <param name="publish_image" value="$(arg publish_image)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
    <param name="camera_convention" value="$(arg camera_convention)"/>
    <param name="max_stamp_lead" value="$(arg max_stamp_lead)"/>
    <param name="max_stamp_age" value="$(arg max_stamp_age)"/>
    <remap from="stereo/left/image_raw" to="$(arg left_image)"/>
    <remap from="stereo/right/image_raw" to="$(arg right_image)"/>
    <remap from="stereo/left/camera_info" to="$(arg left_info)"/>
    <remap from="stereo/right/camera_info" to="$(arg right_info)"/>
    <remap from="PointCloud" to="$(arg cloud)"/>
  </node>
</launch>
