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
endif()

# =============================================================== SLAM (issue 5)
# Section owned by the SLAM work: the ROS-free core `radar_slam_slam` (deskew
# conversion, our fork of MRPT's CGraphSlamEngine and our deciders; MRPT
# headers stay inside src/slam), its ROS glue, the mrpt_graphslam node and
# nodelet, and their tests.
find_package(mrpt-graphslam REQUIRED)
find_package(mrpt-ros1bridge REQUIRED)

add_library(radar_slam_slam
  src/slam/deskew.cpp
  src/slam/mrpt_scan.cpp
  src/slam/keyframes.cpp
  src/slam/radar_nrd.cpp
  src/slam/radar_erd.cpp
  src/slam/deciders.cpp
  src/slam/loop_closer_erd.cpp
  src/slam/engine.cpp
  src/slam/slam_engine.cpp
  src/slam/pipeline.cpp
  src/slam/trajectory_io.cpp
  src/slam/metrics.cpp
  src/slam/synthetic_garage.cpp
)
target_link_libraries(radar_slam_slam radar_slam_core mrpt::graphslam)
# DESIGN.md: CLoopCloserERD segfaults when its headers are compiled at -O2
# (GCC's SLP vectoriser); test_slam_engine runs it.
set_source_files_properties(src/slam/loop_closer_erd.cpp PROPERTIES COMPILE_OPTIONS -fno-tree-slp-vectorize)
target_compile_definitions(radar_slam_slam PRIVATE RADAR_SLAM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(slam_synthetic_bench src/nodes/slam_synthetic_bench_main.cpp)
target_link_libraries(slam_synthetic_bench radar_slam_slam)
target_compile_definitions(slam_synthetic_bench PRIVATE RADAR_SLAM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# ROS glue: the node mrpt_graphslam and the nodelet (added to the package's
# nodelet library, listed in nodelets.xml).
add_library(radar_slam_slam_ros src/ros/slam_ros.cpp)
add_dependencies(radar_slam_slam_ros ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(radar_slam_slam_ros radar_slam_slam radar_slam_ros ${catkin_LIBRARIES})
add_executable(mrpt_graphslam src/nodes/mrpt_graphslam_main.cpp)
target_link_libraries(mrpt_graphslam radar_slam_slam_ros)
target_sources(radar_slam_nodelets PRIVATE src/ros/slam_nodelet.cpp)
target_link_libraries(radar_slam_nodelets radar_slam_slam_ros)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_slam_deskew test/slam/test_deskew.cpp)
  target_link_libraries(test_slam_deskew radar_slam_slam ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_slam_engine test/slam/test_slam_engine.cpp test/slam/test_slam_pipeline.cpp
    TIMEOUT 600)
  target_link_libraries(test_slam_engine radar_slam_slam ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_slam_engine PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_slam_ros test/slam/test_slam_ros.cpp)
  target_link_libraries(test_slam_ros radar_slam_slam_ros mrpt::ros1bridge ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})

  add_rostest_gtest(test_slam_node test/slam/slam_node.test test/slam/test_slam_node.cpp)
  target_link_libraries(test_slam_node radar_slam_slam_ros ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(test_slam_node mrpt_graphslam)

  catkin_add_gtest(test_slam_garage test/slam/test_slam_garage.cpp TIMEOUT 900)
  target_link_libraries(test_slam_garage radar_slam_slam ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_slam_garage PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
endif()
