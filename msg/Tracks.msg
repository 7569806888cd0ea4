# The confirmed tracks of one point cloud (people_tracker), stamp = the cloud's.
Header header
Track[] tracks
