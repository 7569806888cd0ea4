<launch>
  <!-- The flight pipeline on a real stack: PX4 SITL + Gazebo + MAVROS (the paper's setup) or a
       vehicle, with the camera, tf and MAVROS as they come; nothing of the simulator. README: "Fly
       it". point_cloud_generator -> temporal_octomap -> landing_commander (+ people_tracker with
       method:=predict), the camera mount and, where MAVROS does not publish it, map -> base_link. -->

  <!-- vehicle link -->
  <arg name="mavros" default="/mavros" doc="MAVROS namespace"/>
  <arg name="vehicle" default="mavros" doc="mavros: a real MAVROS runs elsewhere | bridge: the package's pymavlink bridge runs as /mavros on fcu_url (a machine without MAVROS)"/>
  <arg name="fcu_url" default="udp://:14540@127.0.0.1:14557" doc="the bridge's link (vehicle:=bridge), MAVROS syntax: udp://[bind]:port@[remote]:port, serial:///dev/ttyACM0:921600"/>
  <arg name="use_sim_time" default="false" doc="true: every node on /clock (Gazebo); false leaves /use_sim_time alone"/>

  <!-- frames -->
  <arg name="map_frame" default="map" doc="MAVROS local frame (ENU)"/>
  <arg name="base_frame" default="base_link" doc="vehicle frame (FLU)"/>
  <arg name="ground_z" default="0.0" doc="m, the ground's height in map_frame (MAVROS's local z is 0 at the EKF origin, usually the take-off point): the octomap's footprint and height band, the generator's fallback plane"/>
  <arg name="pose_tf" default="auto" doc="map -> base_link from mavros/local_position/pose: auto (only while no other node publishes it) | true (always) | false (MAVROS local_position/tf/send: true or another source)"/>
  <arg name="publish_camera_tf" default="true" doc="base_frame -> camera_frame -> optical_frame from the args below (false: a URDF publishes them)"/>
  <arg name="camera_frame" default="stereo_cam" doc="camera body frame (x forward, z up)"/>
  <arg name="optical_frame" default="stereo_cam_optical" doc="left camera optical frame (REP 103: z forward, x right, y down)"/>
  <arg name="camera_xyz" default="[0.01, 0.025, -0.035]" doc="m, camera_frame's origin in base_frame"/>
  <arg name="camera_rpy" default="[0.0, 1.5708, 0.0]" doc="rad, roll, pitch, yaw of camera_frame in base_frame (default: looking down)"/>

  <!-- camera -->
  <arg name="stereo" default="/stereo" doc="namespace of left/right image_raw and camera_info"/>
  <arg name="left_image" default="$(arg stereo)/left/image_raw" doc="left rectified image (a driver's own name, e.g. /zed/left/image_rect_color)"/>
  <arg name="right_image" default="$(arg stereo)/right/image_raw" doc="right rectified image"/>
  <arg name="left_info" default="$(arg stereo)/left/camera_info" doc="left camera_info"/>
  <arg name="right_info" default="$(arg stereo)/right/camera_info" doc="right camera_info"/>
  <arg name="camera_convention" default="" doc="frame of the images: optical (REP 103) | body (a camera link, x forward: the cloud comes out in it); empty: the config's value"/>

  <!-- point_cloud_generator -->
  <arg name="point_cloud_generator" default="true" doc="false: the clouds come from elsewhere (a bag)"/>
  <arg name="detector_backend" default="" doc="empty: the config's value (chosen from the weights file) | builtin (trained on synthetic renders) | onnx (YOLOv8/YOLOv5 ONNX export: real cameras) | ultralytics (.pt)"/>
  <arg name="detector_weights" default="" doc="weights file; empty: the config's value (the builtin models/person_detector.pt)"/>
  <arg name="detector_confidence" default="" doc="detection score threshold; empty: the config's value"/>
  <arg name="detector_device" default="" doc="cpu | cuda; empty: the config's value"/>
  <arg name="detector_threads" default="" doc="torch CPU threads; empty: the config's value"/>
  <arg name="detector_max_range" default="" doc="m, farthest plausible stereo depth; empty: the config's value"/>

  <!-- temporal_octomap -->
  <arg name="temporal_octomap" default="true"/>
  <arg name="octomap_resolution" default="" doc="m, voxel edge and grid cell; empty: the config's value"/>
  <arg name="octomap_lifetime" default="" doc="s a map node in the camera's view lives without a new observation; empty: the config's value"/>
  <arg name="octomap_memory" default="" doc="s a map node out of view is kept (&gt;= octomap_lifetime; 0: the whole flight; empty: the config's value, 120 s or octomap_lifetime if longer)"/>
  <arg name="trail_memory" default="" doc="s the trail of a person seen walking stays out of the choice of targets while a candidate is left off the trails (predict); 0: no trails; empty: the config's value, 60"/>
  <arg name="octomap_memory_confirmation" default="" doc="occupancy a map node reaches before it is kept out of view (0.9: three scans); empty: the config's value"/>
  <arg name="octomap_footprint_height" default="" doc="m: a ground cell counts as looked at only when the column up to this height above it is in the image (a standing person there in view whole); empty: the config's value, 1.8"/>
  <arg name="octomap_max_range" default="" doc="m from the camera; farther points are ignored; empty: the config's value"/>

  <!-- landing_commander (+ people_tracker) -->
  <arg name="landing_commander" default="true"/>
  <arg name="method" default="predict" doc="predict: people_tracker runs and the commander avoids the people's predicted paths (recommended) | paper: the paper's commander (reproduction mode)"/>
  <arg name="safety_dist" default="2.0" doc="m, safety radius around every occupied and unknown cell"/>
  <arg name="safety_mode" default="kernel" doc="kernel (the paper's square) | clearance (disc)"/>
  <arg name="selection" default="" doc="nearest | score (distance weighed against clearance); empty: score with method predict, nearest (the paper's rule) with method paper"/>
  <arg name="selection_margin" default="" doc="m beyond safety_dist a new target must be free; empty: the config's value"/>
  <arg name="approach_altitude" default="" doc="m, local z of the approach; empty: the config's value"/>
  <arg name="map_timeout" default="" doc="s without a fresh map: hold, never descend; empty: the config's value"/>
  <arg name="engage_on_offboard" default="" doc="a pilot's switch to OFFBOARD engages (the authors' behaviour); ~engage always does; empty: the config's value"/>
  <arg name="auto_engage" default="" doc="engage as soon as the vehicle is armed and airborne; empty: the config's value"/>
  <arg name="land_to_base" default="" doc="search from home (mavros/home_position/home; the local origin until it comes) instead of the vehicle; empty: the config's value"/>

  <!-- evaluation (Gazebo ground truth) -->
  <arg name="evaluate" default="false" doc="true: the evaluator against Gazebo's model states"/>
  <arg name="model_states" default="/gazebo/model_states" doc="Gazebo's model states (evaluate)"/>
  <arg name="world_offset" default="" doc="m, the vehicle's spawn point in Gazebo's world (MAVROS's map origin), subtracted from the model states (evaluate); empty: the config's value"/>
  <arg name="summary_path" default="evaluation_summary.json" doc="the evaluator's summary JSON (relative to ROS_HOME)"/>
  <arg name="rviz" default="false" doc="true: rviz with the pipeline view (config/rviz/pipeline.rviz)"/>
  <arg name="output" default="screen"/>

  <param if="$(arg use_sim_time)" name="/use_sim_time" value="true"/>

  <include if="$(eval vehicle == 'bridge')" file="$(find safety_pipeline)/launch/vehicle.launch">
    <arg name="emulator" value="false"/>
    <arg name="fcu_url" value="$(arg fcu_url)"/>
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="child_frame_id" value="$(arg base_frame)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <node unless="$(eval pose_tf is False)" pkg="safety_pipeline" type="pose_tf" name="pose_tf" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/pose_tf.yaml"/>
    <param name="publish" type="str" value="$(arg pose_tf)"/>
    <param name="frame_id" value="$(arg map_frame)"/>
    <param name="child_frame_id" value="$(arg base_frame)"/>
    <remap from="mavros/local_position/pose" to="$(arg mavros)/local_position/pose"/>
  </node>
  <group if="$(arg publish_camera_tf)">
    <node pkg="safety_pipeline" type="static_transform" name="camera_mount_tf" output="$(arg output)">
      <param name="frame_id" value="$(arg base_frame)"/>
      <param name="child_frame_id" value="$(arg camera_frame)"/>
      <rosparam param="xyz" subst_value="true">$(arg camera_xyz)</rosparam>
      <rosparam param="rpy" subst_value="true">$(arg camera_rpy)</rosparam>
    </node>
    <node pkg="safety_pipeline" type="static_transform" name="camera_optical_tf" output="$(arg output)">
      <param name="frame_id" value="$(arg camera_frame)"/>
      <param name="child_frame_id" value="$(arg optical_frame)"/>
      <rosparam param="rpy">[-1.5707963267948966, 0.0, -1.5707963267948966]</rosparam>
    </node>
  </group>

  <include if="$(arg point_cloud_generator)" file="$(find safety_pipeline)/launch/point_cloud_generator.launch">
    <arg name="backend" value="$(arg detector_backend)"/>
    <arg name="weights" value="$(arg detector_weights)"/>
    <arg name="confidence" value="$(arg detector_confidence)"/>
    <arg name="device" value="$(arg detector_device)"/>
    <arg name="threads" value="$(arg detector_threads)"/>
    <arg name="max_range" value="$(arg detector_max_range)"/>
    <arg name="ground_frame" value="$(arg map_frame)"/>
    <arg name="ground_z" value="$(arg ground_z)"/>
    <arg name="left_image" value="$(arg left_image)"/>
    <arg name="right_image" value="$(arg right_image)"/>
    <arg name="left_info" value="$(arg left_info)"/>
    <arg name="right_info" value="$(arg right_info)"/>
    <arg name="camera_convention" value="$(arg camera_convention)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(arg temporal_octomap)" file="$(find safety_pipeline)/launch/temporal_octomap.launch">
    <arg name="resolution" value="$(arg octomap_resolution)"/>
    <arg name="lifetime" value="$(arg octomap_lifetime)"/>
    <arg name="memory" value="$(arg octomap_memory)"/>
    <arg name="memory_confirmation" value="$(arg octomap_memory_confirmation)"/>
    <arg name="footprint_height" value="$(arg octomap_footprint_height)"/>
    <arg name="max_range" value="$(arg octomap_max_range)"/>
    <arg name="ground_z" value="$(arg ground_z)"/>
    <arg name="min_z" value="$(eval ground_z - 1.0)"/>
    <arg name="max_z" value="$(eval ground_z + 3.0)"/>
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="camera_info" value="$(arg left_info)"/>
    <arg name="camera_convention" value="$(arg camera_convention)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(eval landing_commander is True and method == 'predict')" file="$(find safety_pipeline)/launch/people_tracker.launch">
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="camera_info" value="$(arg left_info)"/>
    <arg name="camera_convention" value="$(arg camera_convention)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(arg landing_commander)" file="$(find safety_pipeline)/launch/landing_commander.launch">
    <arg name="predict" value="$(eval method == 'predict')"/>
    <arg name="safety_dist" value="$(arg safety_dist)"/>
    <arg name="safety_mode" value="$(arg safety_mode)"/>
    <arg name="selection" value="$(eval arg('selection') or ('score' if method == 'predict' else 'nearest'))"/>
    <arg name="selection_margin" value="$(arg selection_margin)"/>
    <arg name="trail_memory" value="$(arg trail_memory)"/>
    <arg name="approach_altitude" value="$(arg approach_altitude)"/>
    <arg name="map_timeout" value="$(arg map_timeout)"/>
    <arg name="engage_on_offboard" value="$(arg engage_on_offboard)"/>
    <arg name="auto_engage" value="$(arg auto_engage)"/>
    <arg name="land_to_base" value="$(arg land_to_base)"/>
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="mavros" value="$(arg mavros)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(arg evaluate)" file="$(find safety_pipeline)/launch/evaluator.launch">
    <arg name="safety_radius" value="$(arg safety_dist)"/>
    <arg name="safety_mode" value="$(arg safety_mode)"/>
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="model_states" value="$(arg model_states)"/>
    <arg name="world_offset" value="$(arg world_offset)"/>
    <arg name="summary_path" value="$(arg summary_path)"/>
    <arg name="mavros" value="$(arg mavros)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find safety_pipeline)/config/rviz/pipeline.rviz"/>
</launch>
