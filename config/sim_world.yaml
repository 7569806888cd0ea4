# sim_world parameters, each with its default (docs/nodes/sim_world.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
world: ''                     # scenario YAML or Gazebo SDF world (.world / .sdf) (the path of a scenario YAML or a Gazebo SDF world)
physics_rate: 20.0            # social-force steps and /clock ticks per sim second (in [20, 1000] Hz)
# width: 640                  # image width, px (>= 16); default: the scenario's camera section, else 640
# height: 480                 # image height, px (>= 16); default: the scenario's camera section, else 480
# hfov: 1.65                  # rad, horizontal field of view (in [0.1, 2.8] rad); default: the scenario's camera section, else 1.65
# baseline: 0.08              # m between the cameras (in (0, 2] m); default: the scenario's camera section, else 0.08
# camera_rate: 20.0           # stereo pairs per sim second (in (0, physics_rate]); default: the scenario's camera section, else 20.0
# mount_xyz: [0.01, 0.025, -0.035]  # m, the camera's position on base_link ([x, y, z] (3 finite numbers, m)); default: the scenario's camera section, else [0.01, 0.025, -0.035]
real_time_factor: 1.0         # sim seconds per wall second (at most; lower when the machine cannot keep up) (in (0, 100])
people_rate: 10.0             # ground-truth people and markers per sim second (in (0, physics_rate])
default_pose: [0.0, 0.0, 10.0, 0.0]  # x, y, z, yaw of base_link in map until the first vehicle pose ([x, y, z, yaw] (4 finite numbers))
frame_id: map                 # the world frame (MAVROS's local ENU frame) (a frame name); older name map_frame
base_frame: base_link         # the vehicle frame (a frame name)
camera_frame: stereo_cam      # the camera body frame (x forward, z up) (a frame name)
optical_frame: stereo_cam_optical  # the left camera's optical frame (a frame name)
clock: sim                    # sim: publish /clock and stamp everything with sim time; wall: a camera driver beside a real clock (needs /use_sim_time false): no /clock, every stamp is ROS's wall time (real_stack.test) (one of sim, wall)
publish_camera_tf: true       # false leaves the camera mount to another node (a URDF, safety_pipeline.launch)
camera_convention: optical    # the images' frame: optical (optical_frame) or body (camera_frame, as a Gazebo camera link) (one of optical, body)
