<?xml version="1.0"?>
<package format="3">
  <name>safety_pipeline</name>
  <version>0.1.0</version>
  <description>
    Safe landing of a multirotor in populated areas: a stereo person detector triangulates
    people into a point cloud, a Temporal OctoMap keeps them with a lifetime per node and
    projects them to an occupancy grid, and a landing commander inflates the grid by a safety
    radius and flies a PX4 vehicle through MAVROS to the nearest safe point. Includes an
    embedded simulator and an evaluation node.
  </description>
  <maintainer email="safety-pipeline@example.org">safety_pipeline developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <!-- temporal octomap (C++): build and run dependencies -->
  <depend>nav_msgs</depend>
  <depend>octomap</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>visualization_msgs</depend>

  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>gazebo_msgs</exec_depend>
  <exec_depend>mavros_msgs</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>   <!-- run_scenarios figures -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rosgraph</exec_depend>     <!-- mission_monitor: the freeze_bridge fault -->
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>roslaunch</exec_depend>   <!-- run_scenarios: one roslaunch per mission -->
  <exec_depend>rosnode</exec_depend>     <!-- mission_monitor: the stop_map fault -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>    <!-- pose_tf: other publishers of the vehicle pose -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>rostest</test_depend>
</package>
