<?xml version="1.0"?>
<package format="3">
  <name>mavros_msgs</name>
  <version>1.5.0</version>
  <description>
    Wire-compatible subset of MAVROS's mavros_msgs (State, ExtendedState, HomePosition,
    SetMode, CommandBool) for machines where MAVROS is not installed. safety_pipeline's setup builds it
    only when no real mavros_msgs is found; with real MAVROS the real package is used.
  </description>
  <maintainer email="safety-pipeline@example.org">safety_pipeline developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>geographic_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
