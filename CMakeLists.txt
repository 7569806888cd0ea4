cmake_minimum_required(VERSION 3.10)
project(safety_pipeline)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation nav_msgs roscpp sensor_msgs
  std_msgs tf2 tf2_ros visualization_msgs)
find_package(octomap REQUIRED)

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
  Track.msg
  Tracks.msg
)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_temporal_octomap
  CATKIN_DEPENDS geometry_msgs message_runtime nav_msgs roscpp sensor_msgs std_msgs tf2 tf2_ros visualization_msgs
  DEPENDS OCTOMAP
)

# ---- Python nodes and tools: one catkin_install_python block per component.
catkin_install_python(PROGRAMS scripts/message_validator DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# landing commander (Python)
catkin_install_python(PROGRAMS scripts/landing_commander scripts/bench_landing scripts/evaluate_bag
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# rviz views
catkin_install_python(PROGRAMS scripts/rviz_check DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# parameter declarations -> config YAML and docs tables
catkin_install_python(PROGRAMS scripts/param_tables DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# simulator (Python)
catkin_install_python(PROGRAMS scripts/sim_world scripts/bench_sim DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/vehicle_emulator scripts/mavros_bridge scripts/mission_driver
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# evaluator (Python)
catkin_install_python(PROGRAMS scripts/evaluator DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# end to end (Python)
catkin_install_python(PROGRAMS scripts/mission_monitor scripts/run_scenarios scripts/cpu_share scripts/bench_pipeline
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# point cloud generator (Python)
catkin_install_python(PROGRAMS scripts/point_cloud_generator scripts/train_detector scripts/eval_detector scripts/export_yolo
  scripts/train_yolo DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# people tracker (Python)
catkin_install_python(PROGRAMS scripts/people_tracker scripts/bench_tracking
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# real stack (Python): the vehicle pose in tf, the camera mount
catkin_install_python(PROGRAMS scripts/pose_tf scripts/static_transform DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# temporal octomap (C++)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-O2)
include_directories(include ${catkin_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
add_library(${PROJECT_NAME}_temporal_octomap src/temporal_octomap/conversions.cpp src/temporal_octomap/temporal_octomap.cpp)
target_link_libraries(${PROJECT_NAME}_temporal_octomap ${catkin_LIBRARIES} ${OCTOMAP_LIBRARIES})
add_dependencies(${PROJECT_NAME}_temporal_octomap ${catkin_EXPORTED_TARGETS})
add_executable(temporal_octomap src/temporal_octomap/temporal_octomap_node.cpp)
target_link_libraries(temporal_octomap ${PROJECT_NAME}_temporal_octomap ${catkin_LIBRARIES})
add_dependencies(temporal_octomap ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
add_executable(bench_temporal_octomap src/temporal_octomap/bench_temporal_octomap.cpp)
target_link_libraries(bench_temporal_octomap ${PROJECT_NAME}_temporal_octomap)
install(TARGETS bench_temporal_octomap ${PROJECT_NAME}_temporal_octomap temporal_octomap
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
catkin_install_python(PROGRAMS scripts/bench_octomap DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/rostest/message_validator.test)
  # landing commander tests
  add_rostest(test/rostest/landing_commander.test)
  # The shared bags lie beside the checkout (../shared/data); the package folder in the workspace
  # links to the checkout's files, so the real path of package.xml finds it.
  get_filename_component(_landing_repo "${PROJECT_SOURCE_DIR}/package.xml" REALPATH)
  get_filename_component(_landing_repo "${_landing_repo}" DIRECTORY)
  add_rostest(test/rostest/landing_commander_bag.test ARGS bag:=${_landing_repo}/../shared/data/bags/Test4.bag)
  add_rostest(test/rostest/hostile_commander.test)
  add_rostest(test/rostest/landing_commander_authors.test)
  add_rostest(test/rostest/landing_commander_home.test)
  # rviz views tests
  add_rostest(test/rostest/rviz_views.test)
  # simulator tests
  add_rostest(test/rostest/sim_world.test)
  add_rostest(test/rostest/sim_vehicle.test)
  add_rostest(test/rostest/sim_vehicle_mission.test)
  add_rostest(test/rostest/mavros_bridge_hostile.test)
  add_rostest(test/rostest/mavros_bridge_signed.test)
  # evaluator tests
  add_rostest(test/rostest/evaluator.test)
  # end to end tests
  add_rostest(test/rostest/missions.test)
  add_rostest(test/rostest/ray_campaign.test)
  add_rostest(test/rostest/walker_scenarios.test)
  # point cloud generator tests
  add_rostest(test/rostest/point_cloud_generator.test)
  # people tracker tests
  add_rostest(test/rostest/people_tracker.test)
  add_rostest(test/rostest/landing_commander_predict.test)
  # temporal octomap tests
  catkin_add_gtest(test_temporal_octomap test/gtest/test_temporal_octomap.cpp test/gtest/test_temporal_octomap_conversions.cpp)
  target_link_libraries(test_temporal_octomap ${PROJECT_NAME}_temporal_octomap)
  add_rostest(test/rostest/temporal_octomap.test)
  add_rostest(test/rostest/temporal_octomap_sim_time.test)
  add_rostest(test/rostest/temporal_octomap_memory.test)
  add_rostest(test/rostest/temporal_octomap_real_stack.test)
  add_rostest(test/rostest/hostile_perception.test)
  # real stack tests
  add_rostest(test/rostest/pose_tf.test)
  add_rostest(test/rostest/real_stack.test)
  add_rostest(test/rostest/real_stack.test ARGS camera_convention:=body)
endif()
