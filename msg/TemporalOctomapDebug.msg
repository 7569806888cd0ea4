# Per insertion timings and counts of the temporal octomap.
std_msgs/Header header   # stamp of the inserted cloud
float32 transform_ms
float32 insert_ms
float32 footprint_ms
float32 expire_ms
float32 projection_ms
float32 total_ms
uint32 points_used
uint32 points_invalid     # NaN / inf
uint32 points_out_of_range
uint32 nodes              # leaf nodes in the tree after the update
uint32 nodes_expired      # removed in this update
uint32 map_width          # cells of the projected map
uint32 map_height
