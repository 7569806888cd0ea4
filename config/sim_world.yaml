# sim_world defaults (docs/nodes/sim_world.md). The camera (width, height, hfov, baseline,
# camera_rate, mount_xyz) defaults to the authors' Gazebo camera: 640x480, hfov 1.65 rad,
# baseline 0.08 m, 20 Hz; a scenario's camera section or the launch args override it.
physics_rate: 20.0          # Hz of sim time: social-force steps and /clock ticks
people_rate: 10.0           # Hz of sim time: ground-truth people and markers
real_time_factor: 1.0       # sim seconds per wall second (at most; lower when the machine cannot keep up)
default_pose: [0.0, 0.0, 10.0, 0.0]   # x, y, z, yaw of base_link in map until the first vehicle pose
map_frame: map
base_frame: base_link
camera_frame: stereo_cam
optical_frame: stereo_cam_optical
