cmake_minimum_required(VERSION 3.10)
project(mavros_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs geographic_msgs)

add_message_files(FILES State.msg ExtendedState.msg HomePosition.msg)
add_service_files(FILES SetMode.srv CommandBool.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs geographic_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs geographic_msgs)
