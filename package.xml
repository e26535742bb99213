<?xml version="1.0"?>
<package format="2">
  <name>radar_slam</name>
  <version>0.1.0</version>
  <description>
    Indoor localisation and mapping from four 77 GHz automotive corner radars:
    a CAN-to-PointCloud aggregator, the DDAF radar-to-LaserScan nodelet with a
    truthful time_increment, a patched MRPT graph SLAM node that deskews every
    beam, a dead-reckoning EKF, a garage simulator with ground truth and an
    evaluator.
  </description>
  <maintainer email="maintainers@users.noreply.radarslam.example">radar_slam maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>rosbag</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>message_filters</depend>
  <depend>laser_geometry</depend>
  <!-- System libraries, by rosdep key (on Debian bookworm: libmrpt-graphslam-dev and
       libmrpt-ros1bridge-dev for mrpt2, libeigen3-dev, libyaml-cpp-dev, zlib1g-dev;
       scripts/setup.sh installs them). -->
  <depend>mrpt2</depend>
  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>zlib</depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <depend>boost</depend>
  <depend>libpcl-all-dev</depend>
  <depend>pcl_conversions</depend>

  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-scipy</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>gmock</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>can-utils</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelets.xml"/>
  </export>
</package>
