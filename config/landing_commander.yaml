# landing_commander defaults (docs/nodes/landing_commander.md has every parameter).
# Search
safety_dist: 2.0              # m, safety radius around every occupied (and unknown) cell (0..50)
safety_mode: kernel           # kernel (the paper's mean kernel, a square of side 2k+1) | clearance (Euclidean disc)
occupied_threshold: 50        # grid value from which a cell counts as occupied
unknown_is_free: false        # true: unknown cells may be landed on (unsafe); the border band never is
selection: nearest            # nearest | score (distance weighed against clearance)
selection_margin: 0.5         # m beyond safety_dist a new target must be free; a chosen one stays valid within safety_dist
fcu_timeout: 1.5               # s without FCU messages (state, extended_state, pose) -> link lost, command nothing
land_to_base: false           # search from home (mavros/home_position/home; the local origin until it comes)
max_targets: 20               # targets published, best first
score_clearance_weight: 2.0   # m of extra flight per m of clearance below the goal (selection: score)
score_clearance_goal: 4.0     # m, clearance that costs nothing; also the cap of published clearances
score_pool: 64                # nearest candidates ranked by score
# Dynamic stride (paper Eq. 3-4), for very large maps
dynamic_stride: false
stride_coef: 0.02             # a of Eq. 4 (initial value; corrected from the measured times)
target_proc_time: 20.0        # ms, T of Eq. 4
minimum_stride: 1
max_candidates: 1000000       # candidates at most per map: the stride is raised beyond (bounds the k-d tree)
# Bounds of an acceptable input (beyond them a map or tracks message is dropped with an error)
max_cells: 9000000            # width x height of a grid
min_resolution: 0.05          # m
max_resolution: 10.0          # m
max_extent: 5000.0            # m, side of a grid and distance of its corners from the frame origin
max_stamp_lead: 0.5          # s a header.stamp / map_load_time may lie ahead of now
max_stamp_age: 60.0           # s, an older stamp is from another clock (replay bags with use_sim_time and --clock)
# State machine
approach_altitude: 10.0       # m (local frame z)
arrival_tolerance: 0.3        # m, 3-D distance to the approach setpoint that counts as arrived
map_timeout: 3.0              # s without a valid map, or since its oldest stamp -> hold, never descend
walking_speed: 1.5            # m/s of an unseen person: a map older than safety_dist / walking_speed pauses the last part of the descent
max_target_distance: 100.0    # m, horizontal: a target farther from the vehicle is never selected
descent: auto_land            # auto_land (PX4 AUTO.LAND, the paper) | offboard (controlled descent)
descent_rate: 1.0             # m/s, descent: offboard
offboard_warmup: 1.0          # s of setpoint stream before OFFBOARD is requested (>= 1)
request_interval: 1.0         # s between repeated set_mode requests
engage_on_offboard: true      # a pilot's switch to OFFBOARD engages (the authors' behaviour)
auto_engage: false            # engage as soon as the vehicle is armed and airborne
setpoint_rate: 30.0           # Hz (20..200)
# Frames
frame_id: map                 # setpoint and target frame (MAVROS local frame)
pose_source: topic            # topic (mavros/local_position/pose) | tf (frame_id -> base_frame)
base_frame: base_link
# Predicted occupancy of tracked people (beyond the paper; docs/nodes/people_tracker.md)
predict: false                # true: the cells the tracked people may reach are obstacles too
prediction_horizon: 3.0       # s of each track's path marked
prediction_sigma: 2.0         # standard deviations of position uncertainty widening the path
prediction_max_std: 0.5       # m, cap of the position std that widens the path
person_radius: 0.4            # m, body radius around the predicted path
land_speed: 0.7               # m/s, AUTO.LAND's descent speed (PX4 MPC_LAND_SPEED), for the expected touchdown
touchdown_margin: 2.0         # s after the expected touchdown a predicted path must keep clear of the target
path_min_speed: 0.5           # m/s below which (or below prediction_sigma velocity stds) a track counts as standing
