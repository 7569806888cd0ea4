# evaluator defaults (docs/nodes/evaluator.md has every parameter).
safety_radius: 2.0                      # m, ground-truth inflation around each person and the success rule
safety_mode: kernel                     # ground-truth inflation element, as the landing commander's: kernel (square) | clearance (disc)
publish_rate: 10.0                      # Hz of ~stats (ROS time: follows /clock under use_sim_time)
summary_path: evaluation_summary.json   # summary JSON written at touchdown and at shutdown; relative to ROS_HOME; "" = none
frame_id: map                           # frame of people, pose, grids and targets
sync_slop: 0.1                          # s, largest stamp difference of an occupancy_output and its targets
gazebo_prefixes: [actor, Nurse]         # gazebo/model_states names that are people
world_offset: [0.0, 0.0, 0.0]           # m, the map origin (the vehicle's spawn point) in Gazebo's world frame
ground_truth_size: 300.0                # m, side of the published ground truth around the map origin; 0: the map's cells
max_cells: 4000000                      # cell budget of one grid and of the safety element; a larger one is dropped
max_stamp_lead: 0.5                    # s, messages stamped further ahead of now are dropped
max_stamp_age: 300.0                    # s, messages stamped longer ago are dropped
