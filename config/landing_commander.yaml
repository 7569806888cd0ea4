# landing_commander parameters, each with its default (docs/nodes/landing_commander.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
# Search
safety_radius: 2.0            # m, safety radius around every occupied (and unknown) cell (in (0, 50] m); older name safety_dist
safety_mode: kernel           # kernel (the paper's square mean kernel) or clearance (Euclidean disc) (one of kernel, clearance)
occupied_threshold: 50        # grid value from which a cell is occupied (in 1..100)
unknown_is_free: false        # unknown cells count as free (unsafe); the border band is never a candidate
selection: nearest            # nearest or score (distance weighed against clearance; the node alone defaults to the paper's nearest cell, safety_pipeline.launch sets score with method predict) (one of nearest, score)
max_targets: 20               # targets published, best first (>= 1)
score_clearance_weight: 2.0   # m of extra flight per m of clearance below the goal (selection: score) (finite, >= 0)
score_clearance_goal: 4.0     # m of clearance that costs nothing; also the cap of published clearances (in (0, 50] m)
score_pool: 64                # nearest candidates ranked by score (>= 1)
dynamic_stride: false         # Eq. 3-4 stride for very large maps
stride_coef: 0.02             # a of Eq. 4, initial value (corrected from the measured times) (finite, > 0)
target_proc_time: 20.0        # ms, T of Eq. 4 (finite, > 0)
minimum_stride: 1             # cells, a whole number; a float (the authors' 2.0) is read as the int, with a warning (a whole number >= 1)
selection_margin: 0.5         # m: a new target must be free within safety_radius + selection_margin; the active one stays valid, and its descent goes on, while it is free within safety_radius (see below) (in [0, 10] m)
max_candidates: 1000000       # candidates at most per map: beyond, the stride is raised (bounds the k-d tree) (>= 1)
land_to_base: false           # rank by distance to home instead of the vehicle: the position of mavros/home_position/home (frame frame_id) once one has come, the local origin until then
# Input bounds
min_resolution: 0.05          # m, smallest acceptable grid resolution (finite, > 0)
max_resolution: 10.0          # m, largest acceptable grid resolution (finite, > 0)
max_extent: 5000.0            # m, the longest grid side and the farthest a grid corner may lie from the frame_id origin (finite, > 0)
max_cells: 9000000            # width × height of an acceptable grid; see [results](../results.md#landing-search) for the cost of a search at this budget (>= 1)
max_stamp_lead: 0.5           # s a header.stamp or map_load_time (maps, tracks) may lie ahead of now (clock skew between machines) (finite, >= 0)
max_stamp_age: 60.0           # s; an older stamp is taken for one of another clock and the message is dropped (replay bags with use_sim_time and --clock) (finite, > 0)
# State machine and frames
approach_altitude: 10.0       # m, z of the approach in frame_id (finite, > 0)
arrival_tolerance: 0.3        # m, 3-D distance to the approach setpoint that counts as arrived; AUTO.LAND holds the point where it is switched on, so this is lost from the safety margin at touchdown (finite, > 0)
map_timeout: 3.0              # s without a valid map, or of map age (see Failsafes), before holding; never descend (finite, > 0)
descent: auto_land            # auto_land (PX4 AUTO.LAND, the paper) or offboard (a controlled descent) (one of auto_land, offboard)
descent_rate: 1.0             # m/s of the offboard descent (finite, > 0)
offboard_warmup: 1.0          # s of setpoint stream before OFFBOARD is requested (>= 1.0 (PX4 wants the stream for 1 s before OFFBOARD))
request_interval: 1.0         # s between repeated set_mode requests (finite, > 0)
engage_on_offboard: true      # the pilot's switch to OFFBOARD engages (the authors' behaviour): a change into OFFBOARD from another mode seen by the node; a vehicle already flying in OFFBOARD under another controller (a mission's take-off) is left alone
auto_engage: false            # engage as soon as armed and airborne (landed state known and not ON_GROUND)
max_target_distance: 100.0    # m, horizontal: a target farther from the vehicle is never selected nor flown to (finite, > 0)
walking_speed: 1.5            # m/s of an unseen person: the touchdown is made on a map at most safety_radius / walking_speed old (1.33 s with the defaults); an older one pauses the last part of the descent (finite, > 0)
fcu_timeout: 1.5              # s without any FCU message (mavros/state, extended_state, local_position/pose) after which the FCU link counts as lost: command nothing (finite, > 0)
setpoint_rate: 30.0           # Hz of the setpoint stream (in 20..200 Hz)
frame_id: map                 # frame of the targets and setpoints (the MAVROS local ENU frame) (a non-empty frame name)
pose_source: topic            # topic (mavros/local_position/pose) or tf (frame_id → base_frame) (topic or tf)
base_frame: base_link         # the vehicle frame looked up with pose_source: tf (a non-empty frame name); older name robot_frame
# Predicted occupancy
land_speed: 0.7               # m/s, AUTO.LAND's descent speed (PX4's MPC_LAND_SPEED), which gives the expected touchdown time; descent: offboard uses descent_rate (finite, > 0)
touchdown_margin: 2.0         # s after the expected touchdown during which a predicted path must keep clear of the target too (finite, >= 0)
predict: false                # true: subscribe tracks and mark the cells the tracked people may reach as obstacles (the node alone defaults to the paper; every launch with a tracker, safety_pipeline.launch, sim.launch, mission.launch, sets it true)
prediction_horizon: 3.0       # s of each track's path marked (finite, > 0)
prediction_sigma: 2.0         # standard deviations of position uncertainty widening the path (finite, >= 0)
prediction_max_std: 0.5       # m, cap of the position std that widens the path (finite, > 0)
person_radius: 0.4            # m, body radius around the predicted path (finite, >= 0)
path_min_speed: 0.5           # m/s; a track seen slower than this, or slower than prediction_sigma standard deviations of its velocity, counts as standing where it is; one coasting unseen keeps what it was when last seen (finite, >= 0)
standing_memory: 60.0         # s a standing person found at the target (the descent aborted) stays an obstacle where found after the track is lost; 0: not kept (finite, >= 0)
trail_memory: 60.0            # s the trail of a person seen walking (person_radius around each position) stays out of the choice of targets, while a candidate is left off the trails: people come back the way they went, out of the camera's view (joggers on a loop, a footpath); 0: no trails (finite, >= 0)
