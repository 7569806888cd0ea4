# Per stereo pair timings and counts of the point cloud generator.
std_msgs/Header header   # stamp of the stereo pair
float32 detect_ms        # both images, one batch
float32 match_ms
float32 triangulate_ms
float32 total_ms         # callback entry to publish
uint32 detections_left
uint32 detections_right
uint32 matched           # left/right pairs triangulated
uint32 ground_fallback   # detections placed on the ground plane instead
uint32 points            # points published
