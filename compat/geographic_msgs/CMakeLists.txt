cmake_minimum_required(VERSION 3.10)
project(geographic_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation)

add_message_files(FILES GeoPoint.msg)
generate_messages()

catkin_package(CATKIN_DEPENDS message_runtime)
