# evaluator parameters, each with its default (docs/nodes/evaluator.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
safety_radius: 2.0            # m, ground-truth inflation around each person and the success rule (> 0 (finite))
safety_mode: kernel           # the ground truth's inflation element, the landing commander's: kernel (square) or clearance (disc); set it to the commander's (mission.launch does) (kernel or clearance)
publish_rate: 10.0            # Hz of ~stats (ROS time: follows /clock under use_sim_time) (in (0, 100] Hz)
summary_path: evaluation_summary.json  # summary JSON written at touchdown and at shutdown, relative to ROS_HOME (~/.ros); empty: none. Its folder is created at start-up; one that cannot be created or written stops the node
frame_id: map                 # frame of people, pose, grids and targets (a non-empty frame name)
sync_slop: 0.1                # s, largest stamp difference of an occupancy_output and its targets (>= 0 (finite))
gazebo_prefixes: [actor, Nurse]  # Gazebo model names that are people (a non-empty list of non-empty names)
world_offset: [0.0, 0.0, 0.0]  # m, the map origin (the vehicle's spawn point, where MAVROS's map frame starts) in Gazebo's world frame, subtracted from model-state positions; z is accepted for the spawn pose's sake and unused (the evaluation is horizontal); yaw is not applied: MAVROS's local frame is ENU whatever the spawn heading ([x, y, z]: three finite numbers (m))
max_cells: 4000000            # cell budget of one grid and of the safety element; a ground-truth grid over it is not published (with one error line) (in [1, 1e9] cells)
max_stamp_lead: 0.5           # s, messages stamped further ahead of now are dropped (>= 0 s (finite))
max_stamp_age: 300.0          # s, messages stamped longer ago are dropped (> 0 s (finite))
ground_truth_size: 300.0      # m, side of the published ground-truth square around the map origin (>= 0 m (finite; 0: the evaluated grid's own cells))
