cmake_minimum_required(VERSION 3.16)
project(radar_slam)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(ROS_DEPS
  roscpp roslib rosbag nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs visualization_msgs
  diagnostic_msgs diagnostic_updater dynamic_reconfigure tf2 tf2_ros tf2_msgs
  tf2_geometry_msgs message_filters laser_geometry message_generation)

find_package(catkin REQUIRED COMPONENTS ${ROS_DEPS})
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

# ---------------------------------------------------------------- messages
add_message_files(DIRECTORY msg FILES RadarDetection.msg RadarDetectionArray.msg RadarLandmark.msg RadarLandmarkArray.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
generate_dynamic_reconfigure_options(cfg/Ddaf.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES radar_slam_core radar_slam_ros radar_slam_nodelets radar_slam_slam_nodelet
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
  src/can/radar_configure.cpp
  src/core/config.cpp
  src/core/geometry.cpp
  src/core/cli.cpp
  src/core/package_paths.cpp
  src/core/tum.cpp
  src/core/json.cpp
  src/core/text_input.cpp
  src/core/output_file.cpp
  src/aggregator/aggregator.cpp
  src/aggregator/options.cpp
  src/aggregator/runner.cpp
  src/ekf/dead_reckoning_ekf.cpp
  src/ego/ego_motion.cpp
  src/ego/doppler_filter.cpp
  src/ego/twist_filter.cpp
  src/ekf/velocity_fusion.cpp
  src/ddaf/sector_lookup.cpp
  src/ddaf/cell_locator.cpp
  src/ddaf/options.cpp
  src/ddaf/scan_converter.cpp
  src/ddaf/cloud_queue.cpp
)
# No errno from math functions: sqrt stays one instruction in the DDAF hot loop.
target_compile_options(radar_slam_core PRIVATE -fno-math-errno)
# x86-64: the cell locator's AVX2 kernel is one file built with -mavx2 (no
# -mfma, no -march) and chosen at run time only where the CPU has AVX2; the
# rest of the build stays at the baseline (SSE2).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(radar_slam_core PRIVATE src/ddaf/cell_locator_avx2.cpp)
  set_source_files_properties(src/ddaf/cell_locator_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  target_compile_definitions(radar_slam_core PRIVATE RADAR_SLAM_AVX2_KERNEL)
endif()
find_package(ZLIB REQUIRED)
target_link_libraries(radar_slam_core yaml-cpp ZLIB::ZLIB)

# ------------------------------------------------------------- ROS layer
# Conversions and the glue classes shared by nodes and nodelets.
add_library(radar_slam_ros
  src/ros/conversions.cpp
  src/ros/aggregator_ros.cpp
  src/ros/ekf_ros.cpp
  src/ros/ego_motion_ros.cpp
  src/ros/tf_pose_lookup.cpp
  src/ros/ddaf_ros.cpp
  src/offline/bag_merge.cpp
  src/offline/bag_odometry.cpp
  src/offline/candump_to_bag.cpp
  src/offline/queued_sink.cpp
  src/offline/run_offline.cpp
  src/offline/scan_bag_source.cpp
)
add_dependencies(radar_slam_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
target_link_libraries(radar_slam_ros radar_slam_core radar_slam_landmarks ${catkin_LIBRARIES})

add_library(radar_slam_nodelets
  src/ros/can_aggregator_nodelet.cpp
  src/ros/ekf_nodelet.cpp
  src/ros/ego_motion_nodelet.cpp
  src/ros/ddaf_nodelet.cpp
)
target_link_libraries(radar_slam_nodelets radar_slam_ros)

# Executables: thin mains over the libraries above.
add_executable(can_aggregator src/nodes/can_aggregator_main.cpp)
target_link_libraries(can_aggregator radar_slam_ros)
add_executable(odometry_ekf src/nodes/odometry_ekf_main.cpp)
target_link_libraries(odometry_ekf radar_slam_ros)
add_executable(ddaf src/nodes/ddaf_main.cpp)
target_link_libraries(ddaf radar_slam_ros)
add_executable(radar_ego_motion src/nodes/radar_ego_motion_main.cpp)
target_link_libraries(radar_ego_motion radar_slam_ros)
add_executable(radar_configure src/nodes/radar_configure_main.cpp)
target_link_libraries(radar_configure radar_slam_core)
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
target_link_libraries(radar_slam_sim radar_slam_core)
add_executable(simulate_garage src/nodes/simulate_garage_main.cpp)
target_link_libraries(simulate_garage radar_slam_sim radar_slam_ros)

# ------------------------------------------------- landmarks (PCL)
# Corner-reflector landmarks from DDAF points: ROS-free, on PCL's kd-tree and
# Euclidean clustering (Debian libpcl-dev); the behind-a-surface ghost filter
# (src/ghost) on its kd-tree too. evaluate_landmarks scores them
# against the simulator's reflectors (it reads the worlds through radar_slam_sim).
find_package(PCL REQUIRED COMPONENTS common kdtree search segmentation)
# Static (position-independent): radar_slam_ros links the behind-a-surface
# ghost filter into the offline pipeline without another shared library.
add_library(radar_slam_landmarks STATIC
  src/landmarks/landmark_detector.cpp
  src/landmarks/landmark_eval.cpp
  src/ghost/behind_surface_filter.cpp
)
set_target_properties(radar_slam_landmarks PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(radar_slam_landmarks PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(radar_slam_landmarks radar_slam_core ${PCL_LIBRARIES})
add_executable(evaluate_landmarks src/nodes/evaluate_landmarks_main.cpp)
target_link_libraries(evaluate_landmarks radar_slam_landmarks radar_slam_sim radar_slam_ros)
# The ROS glue (radar/landmarks, radar/landmark_array), its nodelet and node.
find_package(pcl_conversions REQUIRED)
add_library(radar_slam_landmarks_ros src/ros/landmarks_ros.cpp src/ros/landmarks_nodelet.cpp)
target_include_directories(radar_slam_landmarks_ros PUBLIC ${pcl_conversions_INCLUDE_DIRS})
add_dependencies(radar_slam_landmarks_ros ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(radar_slam_landmarks_ros radar_slam_landmarks radar_slam_ros)
add_executable(radar_landmarks src/nodes/radar_landmarks_main.cpp)
target_link_libraries(radar_landmarks radar_slam_landmarks_ros)

# ----------------------------------------------------------- benchmarks
# Google Benchmark binaries, built by `make bench` (target radar_slam_benchmarks).
find_package(benchmark QUIET)
add_custom_target(radar_slam_benchmarks)
if(benchmark_FOUND)
  add_executable(bench_can EXCLUDE_FROM_ALL test/bench/bench_can.cpp)
  target_link_libraries(bench_can radar_slam_core benchmark::benchmark)
  target_compile_definitions(bench_can PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  add_dependencies(radar_slam_benchmarks bench_can)
  add_executable(bench_ddaf EXCLUDE_FROM_ALL test/bench/bench_ddaf.cpp)
  target_link_libraries(bench_ddaf radar_slam_core benchmark::benchmark)
  add_dependencies(radar_slam_benchmarks bench_ddaf)
  add_executable(bench_sim EXCLUDE_FROM_ALL test/bench/bench_sim.cpp)
  target_link_libraries(bench_sim radar_slam_sim benchmark::benchmark)
  target_compile_definitions(bench_sim PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  add_dependencies(radar_slam_benchmarks bench_sim)
endif()
# Deterministic instruction counts of the converters under callgrind (see the file).
add_executable(profile_ddaf EXCLUDE_FROM_ALL test/bench/profile_ddaf.cpp)
target_link_libraries(profile_ddaf radar_slam_core)
add_dependencies(radar_slam_benchmarks profile_ddaf)

# --------------------------------------------------------------- tests
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  set(TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/test/data)
  set(RADAR_SLAM_VENV "${PROJECT_SOURCE_DIR}/.venv" CACHE PATH "Python virtual environment with the test oracles")

  # pytest suites run with the virtual environment's interpreter (cantools,
  # python-can, evo) and write JUnit XML where catkin_test_results looks.
  function(radar_slam_add_pytest name file)
    set(xml "${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-${name}.xml")
    catkin_run_tests_target("pytest" ${name} "pytest-${name}.xml"
      COMMAND "env RADAR_SLAM_BIN=${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME} RADAR_SLAM_SRC=${PROJECT_SOURCE_DIR} ${RADAR_SLAM_VENV}/bin/python -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/${file} --junitxml=${xml}"
      DEPENDENCIES ${ARGN})
  endfunction()

  add_executable(can_test_tool test/tools/can_test_tool.cpp)
  target_link_libraries(can_test_tool radar_slam_core)
  radar_slam_add_pytest(can_oracles test/python/test_can_oracles.py can_test_tool)
  radar_slam_add_pytest(documented_bus test/python/test_documented_bus.py can_test_tool candump_to_bag)
  radar_slam_add_pytest(radar_configure test/python/test_radar_configure.py radar_configure)
  radar_slam_add_pytest(evaluate test/python/test_evaluate.py)
  radar_slam_add_pytest(floorplan_reach test/python/test_floorplan_reach.py)
  radar_slam_add_pytest(edge_error test/python/test_edge_error.py)
  radar_slam_add_pytest(plot_trajectories test/python/test_plot_trajectories.py)
  radar_slam_add_pytest(plot_landmarks test/python/test_plot_landmarks.py evaluate_landmarks)
  radar_slam_add_pytest(write_report test/python/test_write_report.py)
  radar_slam_add_pytest(evaluate_ego_motion test/python/test_evaluate_ego_motion.py)
  radar_slam_add_pytest(evaluate_landmarks test/python/test_evaluate_landmarks.py evaluate_landmarks)
  radar_slam_add_pytest(ghost_geometry test/python/test_ghost_geometry.py radar_slam_offline)
  radar_slam_add_pytest(moving_objects test/python/test_moving_objects.py simulate_garage radar_slam_offline)
  radar_slam_add_pytest(ego_cli test/python/test_ego_cli.py candump_to_bag radar_slam_offline radar_ego_motion)
  radar_slam_add_pytest(readme test/python/test_readme.py can_aggregator odometry_ekf ddaf mrpt_graphslam radar_ego_motion radar_landmarks
    simulate_garage)
  radar_slam_add_pytest(compare_runs test/python/test_compare_runs.py simulate_garage radar_slam_offline)
  radar_slam_add_pytest(robustness test/python/test_robustness.py candump_to_bag radar_slam_offline simulate_garage)
  radar_slam_add_pytest(robustness_slam test/python/test_robustness_slam.py candump_to_bag radar_slam_offline)
  radar_slam_add_pytest(bundled_lap test/python/test_bundled_lap.py candump_to_bag radar_slam_offline)
  radar_slam_add_pytest(rviz test/python/test_rviz.py ddaf mrpt_graphslam)
  # The install space on its own (scripts/run_tests.sh runs `catkin_make install` first).
  set(xml "${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-install.xml")
  catkin_run_tests_target("pytest" install "pytest-install.xml"
    COMMAND "env RADAR_SLAM_INSTALL=${CMAKE_INSTALL_PREFIX} RADAR_SLAM_SRC=${PROJECT_SOURCE_DIR} ${RADAR_SLAM_VENV}/bin/python -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/python/test_install.py --junitxml=${xml}")
  radar_slam_add_pytest(batch_study test/python/test_batch_study.py simulate_garage radar_slam_offline)

  catkin_add_gtest(test_can test/core/test_candump.cpp test/core/test_dbc.cpp test/core/test_socketcan.cpp)
  target_link_libraries(test_can radar_slam_core ZLIB::ZLIB ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_can PRIVATE TEST_DATA_DIR="${TEST_DATA_DIR}"
    CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_robustness test/core/test_robustness.cpp)
  target_link_libraries(test_robustness radar_slam_core ZLIB::ZLIB ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_robustness PRIVATE TEST_DATA_DIR="${TEST_DATA_DIR}"
    CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_fault_injection test/core/test_fault_injection.cpp test/core/test_source_failure.cpp)
  target_link_libraries(test_fault_injection radar_slam_core ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_fault_injection PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_aggregator test/core/test_config.cpp test/core/test_aggregator.cpp)
  target_link_libraries(test_aggregator radar_slam_core ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_aggregator PRIVATE TEST_DATA_DIR="${TEST_DATA_DIR}"
    CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)

  catkin_add_gtest(test_package_paths test/core/test_package_paths.cpp)
  target_link_libraries(test_package_paths radar_slam_core ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_node_policy test/core/test_node_policy.cpp)
  target_link_libraries(test_node_policy radar_slam_core ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_node_policy PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_ddaf test/core/test_ddaf.cpp)
  target_link_libraries(test_ddaf radar_slam_core ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_ekf test/core/test_ekf.cpp)
  target_link_libraries(test_ekf radar_slam_core ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_ego_motion test/core/test_ego_motion.cpp)
  target_link_libraries(test_ego_motion radar_slam_core ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_ego_motion PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_landmarks test/core/test_landmarks.cpp test/core/test_behind_surface.cpp)
  target_link_libraries(test_landmarks radar_slam_landmarks ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_velocity_fusion test/core/test_velocity_fusion.cpp)
  target_link_libraries(test_velocity_fusion radar_slam_core ${GTEST_MAIN_LIBRARIES})
  catkin_add_gtest(test_conversions test/ros/test_conversions.cpp test/ros/test_bag_merge.cpp test/ros/test_queued_sink.cpp)
  target_link_libraries(test_conversions radar_slam_ros ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_options test/ros/test_options.cpp)
  target_link_libraries(test_options radar_slam_ros ${GTEST_MAIN_LIBRARIES})
  add_dependencies(test_options ${PROJECT_NAME}_gencfg)
  # PCL point types (include/radar_slam/ros/pcl_point_types.h, header-only) against our reader and writer.
  find_package(PCL REQUIRED COMPONENTS common io)
  find_package(pcl_conversions REQUIRED)
  catkin_add_gtest(test_pcl_points test/ros/test_pcl_points.cpp)
  target_include_directories(test_pcl_points PRIVATE ${PCL_INCLUDE_DIRS} ${pcl_conversions_INCLUDE_DIRS})
  target_link_libraries(test_pcl_points radar_slam_ros ${PCL_LIBRARIES} ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_landmarks_ros test/ros/test_landmarks_ros.cpp)
  target_link_libraries(test_landmarks_ros radar_slam_landmarks_ros ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_timing_oracle test/ros/test_timing_oracle.cpp)
  target_link_libraries(test_timing_oracle radar_slam_ros ${GTEST_MAIN_LIBRARIES})

  add_rostest_gtest(test_aggregator_node test/launch/aggregator_node.test test/ros/test_aggregator_node.cpp)
  target_link_libraries(test_aggregator_node radar_slam_ros)
  add_rostest(test/launch/aggregator_nodelet.test DEPENDENCIES test_aggregator_node radar_slam_nodelets)
  add_rostest_gtest(test_aggregator_diagnostics test/launch/aggregator_diagnostics.test test/ros/test_aggregator_diagnostics.cpp)
  target_link_libraries(test_aggregator_diagnostics ${catkin_LIBRARIES})
  add_dependencies(test_aggregator_diagnostics can_aggregator)

  add_rostest_gtest(test_ego_motion_node test/launch/ego_motion_node.test test/ros/test_ego_motion_node.cpp)
  target_link_libraries(test_ego_motion_node radar_slam_ros)
  add_dependencies(test_ego_motion_node radar_ego_motion odometry_ekf)
  add_rostest(test/launch/ego_motion_nodelet.test DEPENDENCIES test_ego_motion_node radar_slam_nodelets)

  # Garage simulator tests (test/sim).
  set(SIM_TEST_DEFS CONFIG_DIR="${PROJECT_SOURCE_DIR}/config" SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
    SIMULATE_GARAGE="$<TARGET_FILE:simulate_garage>")
  catkin_add_gtest(test_sim test/sim/test_sim_geometry.cpp test/sim/test_sim_doppler.cpp test/sim/test_sim_config.cpp
    test/sim/test_sim_ground_truth.cpp
    test/sim/test_sim_trajectory.cpp
    test/sim/test_sim_calibration.cpp test/sim/test_sim_movers.cpp)
  target_link_libraries(test_sim radar_slam_sim ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_sim PRIVATE ${SIM_TEST_DEFS})
  add_dependencies(test_sim simulate_garage)
  catkin_add_gtest(test_sim_outputs test/sim/test_sim_outputs.cpp TIMEOUT 300)
  target_link_libraries(test_sim_outputs radar_slam_sim radar_slam_ros ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_sim_outputs PRIVATE ${SIM_TEST_DEFS})
  add_dependencies(test_sim_outputs simulate_garage)
endif()

# =============================================================== SLAM
# Section owned by the SLAM work: the ROS-free core `radar_slam_slam` (deskew
# conversion, our fork of MRPT's CGraphSlamEngine and our deciders; MRPT
# headers stay inside src/slam), its ROS glue, the mrpt_graphslam node and
# nodelet, and their tests.
find_package(mrpt-graphslam REQUIRED)
find_package(mrpt-ros1bridge REQUIRED)
# The Ceres back end of the whole-graph optimisation (src/slam/graph_optimizer_ceres.cpp).
find_package(Ceres REQUIRED)
# CHOLMOD itself (SuiteSparse, as Ceres uses it): the incremental back end
# keeps and updates its factor (src/slam/graph_optimizer_incremental.cpp).
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR suitesparse/cholmod.h REQUIRED)

add_library(radar_slam_slam
  src/slam/deskew.cpp
  src/slam/mrpt_scan.cpp
  src/slam/line_map.cpp
  src/slam/keyframes.cpp
  src/slam/ini_values.cpp
  src/slam/decisions.cpp
  src/slam/radar_nrd.cpp
  src/slam/radar_erd.cpp
  src/slam/radar_gso.cpp
  src/slam/graph_optimizer.cpp
  src/slam/graph_optimizer_ceres.cpp
  src/slam/graph_optimizer_levmarq.cpp
  src/slam/graph_optimizer_incremental.cpp
  src/slam/deciders.cpp
  src/slam/loop_closer_erd.cpp
  src/slam/radar_graphslam_engine.cpp
  src/slam/slam_engine.cpp
  src/slam/slam_pipeline.cpp
  src/slam/slam_options.cpp
  src/slam/trajectory_io.cpp
  src/slam/metrics.cpp
  src/slam/synthetic_garage.cpp
)
target_link_libraries(radar_slam_slam radar_slam_core mrpt::graphslam Ceres::ceres ${CHOLMOD_LIBRARY})
target_include_directories(radar_slam_slam SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
# CLoopCloserERD segfaulted with its MRPT 2.5.8 headers compiled at -O2 (GCC's
# SLP vectoriser; src/slam/loop_closer_erd.cpp says more); test_slam_engine runs it.
set_source_files_properties(src/slam/loop_closer_erd.cpp PROPERTIES COMPILE_OPTIONS -fno-tree-slp-vectorize)

add_executable(slam_synthetic_bench src/nodes/slam_synthetic_bench_main.cpp)
target_link_libraries(slam_synthetic_bench radar_slam_slam)
if(benchmark_FOUND)
  # Whole-graph optimisation, levmarq against Ceres, 1,000 and 5,000 nodes (make bench).
  add_executable(bench_graph_optimizer EXCLUDE_FROM_ALL test/bench/bench_graph_optimizer.cpp)
  target_link_libraries(bench_graph_optimizer radar_slam_slam benchmark::benchmark)
  target_include_directories(bench_graph_optimizer PRIVATE src/slam)
  add_dependencies(radar_slam_benchmarks bench_graph_optimizer)
endif()

# ROS glue: the node mrpt_graphslam and the nodelet (added to the package's
# nodelet library, listed in nodelets.xml).
add_library(radar_slam_slam_ros src/ros/slam_ros.cpp)
add_dependencies(radar_slam_slam_ros ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(radar_slam_slam_ros radar_slam_slam radar_slam_ros ${catkin_LIBRARIES})
add_executable(radar_slam_offline src/nodes/radar_slam_offline_main.cpp src/offline/slam_sink.cpp)
target_link_libraries(radar_slam_offline radar_slam_slam radar_slam_ros)
add_executable(mrpt_graphslam src/nodes/mrpt_graphslam_main.cpp)
target_link_libraries(mrpt_graphslam radar_slam_slam_ros)
# A library of its own, so that the other nodelets do not load MRPT.
add_library(radar_slam_slam_nodelet src/ros/slam_nodelet.cpp)
target_link_libraries(radar_slam_slam_nodelet radar_slam_slam_ros)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_slam_options test/slam/test_slam_options.cpp src/offline/slam_sink.cpp)
  target_link_libraries(test_slam_options radar_slam_slam radar_slam_ros ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_slam_deskew test/slam/test_deskew.cpp)
  target_link_libraries(test_slam_deskew radar_slam_slam ${GTEST_MAIN_LIBRARIES})

  catkin_add_gtest(test_slam_matching test/slam/test_line_map.cpp test/slam/test_radar_gso.cpp test/slam/test_decisions.cpp
    test/slam/test_decider_params.cpp test/slam/test_graph_optimizer.cpp)
  target_link_libraries(test_slam_matching radar_slam_slam ${GTEST_MAIN_LIBRARIES})
  target_include_directories(test_slam_matching PRIVATE src/slam)
  target_compile_definitions(test_slam_matching PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_slam_engine test/slam/test_slam_engine.cpp test/slam/test_slam_pipeline.cpp
    TIMEOUT 600)
  target_link_libraries(test_slam_engine radar_slam_slam ${GTEST_MAIN_LIBRARIES})
  target_include_directories(test_slam_engine PRIVATE src/slam)
  target_compile_definitions(test_slam_engine PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

  catkin_add_gtest(test_slam_ros test/slam/test_slam_ros.cpp)
  target_link_libraries(test_slam_ros radar_slam_slam_ros mrpt::ros1bridge ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})

  add_rostest_gtest(test_slam_node test/slam/slam_node.test test/slam/test_slam_node.cpp)

  # The product end to end on the bundled lap: replay.launch as nodes and as nodelets.
  # Node-level faults: one binary, a launch file per fault.
  add_rostest_gtest(test_ddaf_scan_time test/launch/ddaf_scan_time.test test/ros/test_ddaf_scan_time.cpp)
  target_link_libraries(test_ddaf_scan_time radar_slam_ros)
  add_dependencies(test_ddaf_scan_time ddaf)
  add_rostest_gtest(test_node_faults test/launch/node_fault_silent_radar.test test/ros/test_node_faults.cpp)
  target_link_libraries(test_node_faults radar_slam_ros)
  target_compile_definitions(test_node_faults PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    AGGREGATOR_BIN="$<TARGET_FILE:can_aggregator>")
  add_dependencies(test_node_faults can_aggregator ddaf mrpt_graphslam)
  add_rostest(test/launch/node_fault_tf.test DEPENDENCIES test_node_faults)
  add_rostest(test/launch/node_fault_landmarks_tf.test DEPENDENCIES test_node_faults radar_landmarks)
  add_rostest(test/launch/node_fault_landmarks_path.test DEPENDENCIES test_node_faults radar_landmarks)
  add_rostest(test/launch/node_fault_landmarks_sight.test DEPENDENCIES test_node_faults radar_landmarks)
  add_rostest(test/launch/node_fault_loop.test DEPENDENCIES test_node_faults)
  add_rostest(test/launch/node_fault_can_down.test DEPENDENCIES test_node_faults)
  add_rostest_gtest(test_replay_e2e test/launch/replay_e2e_nodes.test test/ros/test_replay_e2e.cpp)
  target_link_libraries(test_replay_e2e ${catkin_LIBRARIES})
  add_dependencies(test_replay_e2e ddaf mrpt_graphslam radar_slam_nodelets radar_slam_slam_nodelet)
  add_rostest(test/launch/replay_e2e_nodelets.test DEPENDENCIES test_replay_e2e)
  add_rostest(test/launch/replay_hz_nodes.test DEPENDENCIES ddaf)
  add_rostest(test/launch/replay_hz_nodelets.test DEPENDENCIES radar_slam_nodelets)
  target_link_libraries(test_slam_node radar_slam_slam_ros ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(test_slam_node mrpt_graphslam)

  # CARMEN logs (test/data/radish) to LaserScan bags, relation errors, radar_slam_offline on LaserScan bags.
  radar_slam_add_pytest(radish test/python/test_radish.py radar_slam_offline)

  catkin_add_gtest(test_slam_garage test/slam/test_slam_garage.cpp TIMEOUT 900)
  target_link_libraries(test_slam_garage radar_slam_slam ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_slam_garage PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
endif()

# ============================================================== install
# `catkin_make install` gives a working install space: libraries, nodes and
# tools in lib/radar_slam (where rosrun looks), and launch files, config,
# the bundled recording and the plugin list in share/radar_slam, found at run
# time through the package path (radar_slam::packageDir(), $(find radar_slam)),
# never through a source path baked in at build time. The workspace's package
# folder is a folder of links (scripts/link_workspace.sh), and install() copies
# a link as a link: install from the real paths behind them.
get_filename_component(RADAR_SLAM_REPO "${PROJECT_SOURCE_DIR}/package.xml" REALPATH)
get_filename_component(RADAR_SLAM_REPO "${RADAR_SLAM_REPO}" DIRECTORY)
install(TARGETS
    radar_slam_core radar_slam_ros radar_slam_nodelets radar_slam_sim
    radar_slam_slam radar_slam_slam_ros radar_slam_slam_nodelet radar_slam_landmarks_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS
    can_aggregator odometry_ekf ddaf radar_ego_motion radar_configure candump_to_bag simulate_garage
    mrpt_graphslam radar_slam_offline slam_synthetic_bench radar_landmarks evaluate_landmarks
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY ${RADAR_SLAM_REPO}/include/radar_slam/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY ${RADAR_SLAM_REPO}/launch ${RADAR_SLAM_REPO}/config
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES ${RADAR_SLAM_REPO}/nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The bundled lap (replay.launch's default), not bags/generated/.
install(DIRECTORY ${RADAR_SLAM_REPO}/bags/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/bags
  PATTERN "generated" EXCLUDE PATTERN "figures" EXCLUDE)
# Python tools with the module folder they import from (scripts/lib).
install(PROGRAMS
    ${RADAR_SLAM_REPO}/scripts/evaluate ${RADAR_SLAM_REPO}/scripts/validate_bag
    ${RADAR_SLAM_REPO}/scripts/plot_detections ${RADAR_SLAM_REPO}/scripts/plot_report
    ${RADAR_SLAM_REPO}/scripts/write_report ${RADAR_SLAM_REPO}/scripts/experiment_tables
    ${RADAR_SLAM_REPO}/scripts/radar_slam_batch ${RADAR_SLAM_REPO}/scripts/radar_slam_study
    ${RADAR_SLAM_REPO}/scripts/evaluate_ego_motion
    ${RADAR_SLAM_REPO}/scripts/carmen_to_bag ${RADAR_SLAM_REPO}/scripts/relation_error
    ${RADAR_SLAM_REPO}/scripts/floorplan_reach ${RADAR_SLAM_REPO}/scripts/edge_error
    ${RADAR_SLAM_REPO}/scripts/plot_trajectories ${RADAR_SLAM_REPO}/scripts/compare_runs
    ${RADAR_SLAM_REPO}/scripts/plot_landmarks
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY ${RADAR_SLAM_REPO}/scripts/lib DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  PATTERN "__pycache__" EXCLUDE)
# catkin_package() installed package.xml from the package folder, i.e. the link:
# replace it by the file.
install(CODE "
  set(_pkg_xml \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/package.xml\")
  if(IS_SYMLINK \"\${_pkg_xml}\")
    file(REMOVE \"\${_pkg_xml}\")
    file(COPY \"${RADAR_SLAM_REPO}/package.xml\" DESTINATION \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}\")
  endif()")
