# temporal_octomap parameters, each with its default (docs/nodes/temporal_octomap.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
resolution: 0.5               # m, voxel edge and grid cell (in (0, 10] m); older name res
sensor_model/hit: 0.7         # hit probability (in (0.5, 1))
sensor_model/miss: 0.4        # miss probability (in (0, 0.5))
sensor_model/min: 0.12        # lower clamping probability; a value in [0.5, 1) is replaced by the default with a warning (see below) (in (0, 0.5))
sensor_model/max: 0.97        # upper clamping probability (in (0.5, 1))
occupancy_threshold: 0.5      # probability from which a voxel is occupied (between ~sensor_model/min and ~sensor_model/max); older name Occupancy_Thres
sensor_model/max_range: 30.0  # m from the sensor; farther points and ground are ignored (> 0 m); older name max_range
lifetime: 5.0                 # s; a node in the camera's view not re-observed within it is removed; above 60 s a warning says it is unsafe (the older names add up: decaytime/sec + 1e-9 x decaytime/nsec) (> 0 s); older names decaytime/sec, decaytime/nsec
# memory: 120.0               # s a node out of the camera's view is kept after its last observation; = lifetime makes the expiry ignore the view (the expiry of the paper) (0 (the whole flight) or >= ~lifetime s); default: 120, or lifetime if longer
memory_confirmation: 0.9      # occupancy probability an occupied node must reach (3 scans at sensor_model/hit 0.7) to be kept by ~memory; below it, it expires after ~lifetime in view or not, so a false detection of one frame is not remembered; above ~sensor_model/max, the node is confirmed at that clamp (with a warning) (in [~occupancy_threshold, 1))
ground_z: 0.0                 # m, height of the ground plane of the footprint (finite)
footprint_height: 1.8         # m; a ground cell is in the observed footprint only when the column up to this height above it projects into the image (a standing person there is in view whole, so the detector could have seen them): 0 counts every ground cell in the image, also where a person would be cut by the border (finite and >= 0 m)
occupancy_min_z: -1.0         # m, lower end of the height band of occupied voxels that project as 100 (finite); older name min_z
occupancy_max_z: 3.0          # m, upper end of that band (finite and > ~occupancy_min_z); older name max_z
publish_rate: 2.0             # Hz, timer that expires and publishes when no map went out for its period (expiry shows without clouds) (in (0, 1000] Hz)
max_publish_rate: 30.0        # Hz, at most this often on insertion (above the camera's rate, so that every cloud of a 20 Hz camera gets its map) (in (0, 1000] Hz)
transform_timeout: 0.5        # s a cloud waits for its transform to frame_id (in (0, 60] s)
max_points: 500000            # a cloud with more points, or a width or height above it, is refused; at about 18 ms per 10^5 points (bench_octomap) this bounds one cloud to about 0.1 s (>= 1)
max_stamp_lead: 1.0           # s; a cloud stamped further ahead of now is refused (>= 0 s and < ~lifetime (a cloud stamped further ahead would read as a clock jumping back))
max_stamp_age: 10.0           # s; a cloud stamped further behind now is refused; under use_sim_time these are simulated seconds, so a simulation run much faster than real time ages a delayed cloud as fast, and may need more (> 0 s)
frame_id: map                 # map frame (a frame name)
camera_convention: optical    # convention of the camera_info frame the footprint is cast from: optical (z forward, x right, y down) or body (a camera link, x forward, y left, z up), as the point cloud generator's (one of optical, body)
