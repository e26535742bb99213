cmake_minimum_required(VERSION 3.16)
project(radar_slam)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(ROS_DEPS
  roscpp roslib rosbag nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs
  diagnostic_msgs diagnostic_updater dynamic_reconfigure tf2 tf2_ros tf2_msgs
  tf2_geometry_msgs message_filters laser_geometry message_generation)

find_package(catkin REQUIRED COMPONENTS ${ROS_DEPS})
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

# ---------------------------------------------------------------- messages
add_message_files(DIRECTORY msg FILES RadarDetection.msg RadarDetectionArray.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES radar_slam_core radar_slam_ros radar_slam_nodelets
  CATKIN_DEPENDS roscpp nodelet sensor_msgs geometry_msgs nav_msgs std_msgs message_runtime
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR})

# ------------------------------------------------- ROS-free core library
# Everything here builds without ROS headers: the CAN layer, the aggregator,
# configuration. Nodes and nodelets below are thin wrappers over it.
add_library(radar_slam_core
  src/can/candump.cpp
  src/can/dbc.cpp
  src/can/codec.cpp
  src/can/candump_source.cpp
  src/can/socketcan_source.cpp
  src/can/radar_protocol.cpp
  src/core/config.cpp
  src/core/geometry.cpp
  src/core/cli.cpp
  src/aggregator/aggregator.cpp
  src/ekf/dead_reckoning_ekf.cpp
)
target_compile_definitions(radar_slam_core PRIVATE RADAR_SLAM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
target_link_libraries(radar_slam_core yaml-cpp)

# ------------------------------------------------------------- ROS layer
# Conversions and the glue classes shared by nodes and nodelets.
add_library(radar_slam_ros
  src/ros/conversions.cpp
  src/ros/aggregator_ros.cpp
  src/ros/ekf_ros.cpp
  src/offline/candump_to_bag.cpp
)
add_dependencies(radar_slam_ros ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(radar_slam_ros radar_slam_core ${catkin_LIBRARIES})

add_library(radar_slam_nodelets
  src/ros/can_aggregator_nodelet.cpp
  src/ros/ekf_nodelet.cpp
)
target_link_libraries(radar_slam_nodelets radar_slam_ros)

# Executables: thin mains over the libraries above.
add_executable(can_aggregator src/nodes/can_aggregator_main.cpp)
target_link_libraries(can_aggregator radar_slam_ros)
add_executable(odometry_ekf src/nodes/odometry_ekf_main.cpp)
target_link_libraries(odometry_ekf radar_slam_ros)
add_executable(candump_to_bag src/nodes/candump_to_bag_main.cpp)
target_link_libraries(candump_to_bag radar_slam_ros)

# ------------------------------------------------------ garage simulator
# ROS-free simulator core (world, radar and odometry models, the run) and the
# simulate_garage executable, which writes its bag through candump_to_bag's
# engine. Data files: config/worlds/.
add_library(radar_slam_sim
  src/sim/world.cpp
  src/sim/visibility.cpp
  src/sim/radar_model.cpp
  src/sim/trajectory.cpp
  src/sim/scenario.cpp
  src/sim/simulator.cpp
  src/sim/outputs.cpp
)
target_compile_definitions(radar_slam_sim PRIVATE RADAR_SLAM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
target_link_libraries(radar_slam_sim radar_slam_core)
add_executable(simulate_garage src/nodes/simulate_garage_main.cpp)
target_link_libraries(simulate_garage radar_slam_sim radar_slam_ros)

# Benchmarks (make bench): built only with the radar_slam_benchmarks target.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  if(NOT TARGET radar_slam_benchmarks)
    add_custom_target(radar_slam_benchmarks)
  endif()
  add_executable(bench_sim EXCLUDE_FROM_ALL bench/bench_sim.cpp)
  target_link_libraries(bench_sim radar_slam_sim benchmark::benchmark)
  target_compile_definitions(bench_sim PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  add_dependencies(radar_slam_benchmarks bench_sim)
endif()

# --------------------------------------------------------------- tests
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  set(TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/test/data)

  catkin_add_gtest(test_can test/core/test_candump.cpp test/core/test_dbc.cpp test/core/test_socketcan.cpp)
  target_link_libraries(test_can radar_slam_core ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_can PRIVATE TEST_DATA_DIR="${TEST_DATA_DIR}"
    CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_aggregator test/core/test_config.cpp test/core/test_aggregator.cpp)
  target_link_libraries(test_aggregator radar_slam_core ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_aggregator PRIVATE TEST_DATA_DIR="${TEST_DATA_DIR}"
    CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  # Garage simulator tests (test/sim).
  set(SIM_TEST_DEFS CONFIG_DIR="${PROJECT_SOURCE_DIR}/config" SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
    SIMULATE_GARAGE="$<TARGET_FILE:simulate_garage>")
  catkin_add_gtest(test_sim test/sim/test_sim_geometry.cpp test/sim/test_sim_doppler.cpp test/sim/test_sim_config.cpp
    test/sim/test_sim_trajectory.cpp
    test/sim/test_sim_calibration.cpp)
  target_link_libraries(test_sim radar_slam_sim ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_sim PRIVATE ${SIM_TEST_DEFS})
  add_dependencies(test_sim simulate_garage)
  catkin_add_gtest(test_sim_outputs test/sim/test_sim_outputs.cpp TIMEOUT 300)
  target_link_libraries(test_sim_outputs radar_slam_sim radar_slam_ros ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_sim_outputs PRIVATE ${SIM_TEST_DEFS})
  add_dependencies(test_sim_outputs simulate_garage)
endif()
