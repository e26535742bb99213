<class_libraries>
<library path="lib/libradar_slam_nodelets">
  <class name="radar_slam/CanAggregatorNodelet" type="radar_slam::CanAggregatorNodelet" base_class_type="nodelet::Nodelet">
    <description>CAN-to-PointCloud aggregator for the four corner radars (SocketCAN or candump replay).</description>
  </class>
  <class name="radar_slam/EkfNodelet" type="radar_slam::EkfNodelet" base_class_type="nodelet::Nodelet">
    <description>Dead-reckoning EKF: vehicle/twist to odometry and tf odom->base_link.</description>
  </class>
  <class name="radar_slam/EgoMotionNodelet" type="radar_slam::EgoMotionNodelet" base_class_type="nodelet::Nodelet">
    <description>Doppler ego-motion: radar/points to radar/ego_twist (forward and lateral velocity, yaw rate, covariance).</description>
  </class>
  <class name="radar_slam/DdafNodelet" type="radar_slam::DdafNodelet" base_class_type="nodelet::Nodelet">
    <description>DDAF (or the closest-point converter): radar/points to LaserScan with a truthful time_increment.</description>
  </class>
</library>
<library path="lib/libradar_slam_landmarks_ros">
  <class name="radar_slam/LandmarksNodelet" type="radar_slam::LandmarksNodelet" base_class_type="nodelet::Nodelet">
    <description>Corner-reflector landmarks: ddaf/points to radar/landmarks (MarkerArray) and radar/landmark_array (positions with covariance).</description>
  </class>
</library>
<library path="lib/libradar_slam_slam_nodelet">
  <class name="radar_slam/MrptGraphslamNodelet" type="radar_slam::MrptGraphslamNodelet" base_class_type="nodelet::Nodelet">
    <description>Patched MRPT graph SLAM with per-beam deskew: scan + odometry to map, robot_trajectory, tf map->odom.</description>
  </class>
</library>
</class_libraries>
