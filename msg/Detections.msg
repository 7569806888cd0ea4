# Every detection of one image; header = the image's header (stamp and optical frame).
std_msgs/Header header
Detection[] detections
