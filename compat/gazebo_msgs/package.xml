<?xml version="1.0"?>
<package format="3">
  <name>gazebo_msgs</name>
  <version>2.9.2</version>
  <description>
    Wire-compatible subset of gazebo_ros's gazebo_msgs (ModelStates) for machines where Gazebo's
    ROS interface is not installed. safety_pipeline's setup builds it only when no real
    gazebo_msgs is found; with a real Gazebo the real package is used.
  </description>
  <maintainer email="safety-pipeline@example.org">safety_pipeline developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
