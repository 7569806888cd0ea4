cmake_minimum_required(VERSION 3.10)
project(safety_pipeline)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs)

catkin_python_setup()

add_message_files(FILES
  Detection.msg
  Detections.msg
  EvaluationStats.msg
  LandingCommanderDebug.msg
  LandingTarget.msg
  LandingTargets.msg
  People.msg
  Person.msg
  PointCloudGeneratorDebug.msg
  TemporalOctomapDebug.msg
)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)

# ---- Python nodes and tools: one catkin_install_python block per component.
catkin_install_python(PROGRAMS scripts/message_validator DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# == landing commander (Python) ==
# == simulator (Python) ==
# == temporal octomap (C++) ==

install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/rostest/message_validator.test)
  # == landing commander tests ==
  # == simulator tests ==
  # == temporal octomap tests ==
endif()
