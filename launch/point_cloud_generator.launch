<launch>
  <!-- The point cloud generator: person detector on both stereo images, matching, triangulation (docs/nodes/point_cloud_generator.md).
       Every parameter is in the config (default config/point_cloud_generator.yaml); the args below
       set the ones people change, each only when given. Topics are remappable. -->
  <arg name="config" default="$(find safety_pipeline)/config/point_cloud_generator.yaml" doc="parameter YAML loaded first"/>
  <arg name="backend" default="" doc="chosen from the weights file (.onnx: onnx, .pt: builtin or ultralytics) | builtin (trained here) | onnx (YOLOv8/YOLOv5 ONNX export) | ultralytics (YOLOv8 .pt); a backend named must fit the file; empty: the config's value"/>
  <arg name="weights" default="" doc="weights file (the config's empty value: the builtin models/person_detector.pt); empty: the config's value"/>
  <arg name="confidence" default="" doc="detection score threshold; empty: the config's value"/>
  <arg name="device" default="" doc="cpu | cuda (a GPU index such as 0 is read as cuda, deprecated); empty: the config's value"/>
  <arg name="half" default="" doc="float16 inference (cuda only); empty: the config's value"/>
  <arg name="classes" default="" doc="class ids kept by the YOLOv8 backends; [] keeps all; empty: the config's value"/>
  <arg name="threads" default="" doc="CPU threads of torch and of the builtin's onnxruntime (0: torch's default); empty: the config's value"/>
  <arg name="runtime" default="" doc="builtin only: auto (onnxruntime on the cpu in float32, else torch) | torch | onnxruntime; empty: the config's value"/>
  <arg name="max_range" default="" doc="m, farthest plausible depth; empty: the config's value"/>
  <arg name="ground_frame" default="" doc="frame whose z = ground_z plane is the ground; empty: the config's value"/>
  <arg name="ground_z" default="" doc="m, height of the ground in ground_frame; empty: the config's value"/>
  <arg name="publish_image" default="" doc="annotated left image on ~image; empty: the config's value"/>
  <arg name="camera_convention" default="" doc="optical (z forward, x right, y down) | body (x forward, y left, z up): the images' frame; empty: the config's value"/>
  <arg name="max_stamp_age" default="" doc="s, images stamped further behind now are dropped; empty: the config's value"/>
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
    <rosparam command="load" file="$(arg config)"/>
    <param name="backend" value="$(arg backend)" if="$(eval arg('backend') != '')"/>
    <param name="weights" value="$(arg weights)" if="$(eval arg('weights') != '')"/>
    <param name="confidence" value="$(arg confidence)" if="$(eval arg('confidence') != '')"/>
    <param name="device" value="$(arg device)" if="$(eval arg('device') != '')"/>
    <param name="half" value="$(arg half)" if="$(eval arg('half') != '')"/>
    <rosparam param="classes" subst_value="true" if="$(eval arg('classes') != '')">$(arg classes)</rosparam>
    <param name="threads" value="$(arg threads)" if="$(eval arg('threads') != '')"/>
    <param name="runtime" value="$(arg runtime)" if="$(eval arg('runtime') != '')"/>
    <param name="max_range" value="$(arg max_range)" if="$(eval arg('max_range') != '')"/>
    <param name="ground_frame" value="$(arg ground_frame)" if="$(eval arg('ground_frame') != '')"/>
    <param name="ground_z" value="$(arg ground_z)" if="$(eval arg('ground_z') != '')"/>
    <param name="publish_image" value="$(arg publish_image)" if="$(eval arg('publish_image') != '')"/>
    <param name="camera_convention" value="$(arg camera_convention)" if="$(eval arg('camera_convention') != '')"/>
    <param name="max_stamp_age" value="$(arg max_stamp_age)" if="$(eval arg('max_stamp_age') != '')"/>
    <remap from="stereo/left/image_raw" to="$(arg left_image)"/>
    <remap from="stereo/right/image_raw" to="$(arg right_image)"/>
    <remap from="stereo/left/camera_info" to="$(arg left_info)"/>
    <remap from="stereo/right/camera_info" to="$(arg right_info)"/>
    <remap from="PointCloud" to="$(arg cloud)"/>
  </node>
</launch>
