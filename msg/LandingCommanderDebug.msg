# Per map update timings and counts of the landing commander.
std_msgs/Header header   # stamp of the processed map
float32 convert_ms       # OccupancyGrid -> numpy (and frame check)
float32 safety_map_ms    # inflation by the safety radius
float32 candidates_ms    # extraction of the free cells (with stride)
float32 kdtree_ms        # k-d tree build
float32 query_ms         # nearest / scored target query
float32 total_ms         # safety map + candidates + k-d tree + query (what the dynamic stride controls)
float32 output_ms        # building and publishing the outputs
uint32 map_width
uint32 map_height
float32 map_area          # m^2, width x height x resolution^2
uint32 stride             # candidate sampling stride in cells (1 = every cell)
uint32 candidates
string state              # state machine state: IDLE, HOLD, APPROACH, DESCEND, ABORT, LANDED
string reason             # why the state machine entered its state
