# All model states of a Gazebo world, in the world frame (the layout of gazebo_ros's
# gazebo_msgs/ModelStates: the field types and names fix the md5 sum).
string[] name
geometry_msgs/Pose[] pose
geometry_msgs/Twist[] twist
