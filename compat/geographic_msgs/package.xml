<?xml version="1.0"?>
<package format="3">
  <name>geographic_msgs</name>
  <version>0.5.6</version>
  <description>
    Wire-compatible subset of geographic_msgs (GeoPoint, for mavros_msgs/HomePosition) for
    machines where it is not installed. safety_pipeline's setup builds it only when no real
    geographic_msgs is found.
  </description>
  <maintainer email="safety-pipeline@example.org">safety_pipeline developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
</package>
