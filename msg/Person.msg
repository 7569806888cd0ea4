# One person of the ground truth (simulator or Gazebo), in the frame of the enclosing message.
uint32 id
string name
geometry_msgs/Point position     # m; z = 0 at the feet
geometry_msgs/Vector3 velocity   # m/s
float32 radius                   # m, footprint radius
