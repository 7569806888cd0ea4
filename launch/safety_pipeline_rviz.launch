<launch>
  <!-- safety_pipeline.launch with rviz showing the pipeline (config/rviz/pipeline.rviz). The args
       people change most are taken here; every other arg of safety_pipeline.launch keeps its default. -->
  <arg name="mavros" default="/mavros" doc="MAVROS namespace"/>
  <arg name="vehicle" default="mavros" doc="mavros (a real MAVROS runs elsewhere) | bridge (the package's bridge on fcu_url)"/>
  <arg name="fcu_url" default="udp://:14540@127.0.0.1:14557" doc="the bridge's link (vehicle:=bridge)"/>
  <arg name="use_sim_time" default="false" doc="true: every node on /clock (Gazebo)"/>
  <arg name="pose_tf" default="auto" doc="map -> base_link from mavros/local_position/pose: auto | true | false"/>
  <arg name="publish_camera_tf" default="true" doc="the camera mount from camera_xyz / camera_rpy (false: a URDF)"/>
  <arg name="camera_xyz" default="[0.01, 0.025, -0.035]" doc="m, camera frame in the base frame"/>
  <arg name="camera_rpy" default="[0.0, 1.5708, 0.0]" doc="rad, camera frame in the base frame (default: looking down)"/>
  <arg name="camera_convention" default="optical" doc="frame of the images: optical | body"/>
  <arg name="stereo" default="/stereo" doc="namespace of left/right image_raw and camera_info"/>
  <arg name="left_image" default="$(arg stereo)/left/image_raw" doc="left rectified image"/>
  <arg name="right_image" default="$(arg stereo)/right/image_raw" doc="right rectified image"/>
  <arg name="left_info" default="$(arg stereo)/left/camera_info" doc="left camera_info"/>
  <arg name="right_info" default="$(arg stereo)/right/camera_info" doc="right camera_info"/>
  <arg name="detector_backend" default="" doc="empty: chosen from the weights file | builtin | onnx | ultralytics"/>
  <arg name="detector_weights" default="" doc="weights file (empty: the builtin models/person_detector.pt)"/>
  <arg name="method" default="predict" doc="predict (recommended) | paper (reproduction mode)"/>
  <arg name="safety_dist" default="2.0" doc="m, safety radius"/>
  <arg name="approach_altitude" default="10.0" doc="m, local z of the approach"/>
  <arg name="engage_on_offboard" default="true" doc="a pilot's switch to OFFBOARD engages"/>
  <arg name="evaluate" default="false" doc="true: the evaluator against Gazebo's model states"/>
  <arg name="world_offset" default="[0.0, 0.0, 0.0]" doc="m, the vehicle's spawn point in Gazebo's world (evaluate)"/>
  <arg name="output" default="screen"/>
  <include file="$(find safety_pipeline)/launch/safety_pipeline.launch" pass_all_args="true">
    <arg name="rviz" value="true"/>
  </include>
</launch>
