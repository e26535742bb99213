<launch>
  <!-- The whole stack on the vehicle: CAN aggregator on the configured
       interfaces, odometry EKF, DDAF and the SLAM, as nodelets in one manager
       (nodelet:=false runs them as nodes), optional rviz.
       roslaunch radar_slam tuktuk.launch
       roslaunch radar_slam tuktuk.launch candump_file:=bags/garage_cars1_reflectors_low.candump.gz rviz:=true -->
  <arg name="config" default="$(find radar_slam)/config/tuktuk.yaml" doc="vehicle configuration"/>
  <arg name="candump_file" default="" doc="replay this candump log (real time) instead of live SocketCAN"/>
  <arg name="replay_rate" default="1.0" doc="replay speed factor of candump_file"/>
  <arg name="nodelet" default="true" doc="aggregator, EKF, DDAF and SLAM as nodelets in one manager"/>
  <arg name="manager" default="radar_manager" doc="nodelet manager name"/>
  <arg name="converter" default="ddaf" doc="ddaf or closest"/>
  <arg name="deskew" default="true" doc="SLAM per-beam deskew"/>
  <arg name="slam" default="true" doc="run the SLAM"/>
  <arg name="output_dir" default="" doc="SLAM: write map, trajectory and graph here on shutdown"/>
  <arg name="rviz" default="false" doc="start rviz with config/radar_slam.rviz"/>
  <arg name="landmarks" default="true" doc="corner-reflector landmarks (radar_landmarks) on ddaf/points"/>
  <arg name="landmarks_frame" default="" doc="frame the landmarks are clustered in (map: SLAM's; empty: odom, the frame of ddaf/points)"/>
  <arg name="landmarks_trajectory" default="" doc="nav_msgs/Path by which every landmark observation is placed again (robot_trajectory: SLAM's; empty: off)"/>
  <arg name="radar_velocity" default="false" doc="Doppler ego-motion (radar_ego_motion) fused in the odometry EKF"/>

  <param name="use_sim_time" value="false"/>
  <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <include file="$(find radar_slam)/launch/aggregator.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="candump_file" value="$(arg candump_file)"/>
    <arg name="replay_rate" value="$(arg replay_rate)"/>
    <arg name="nodelet" value="$(arg nodelet)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="with_ekf" value="true"/>
    <arg name="radar_velocity" value="$(arg radar_velocity)"/>
  </include>
  <include file="$(find radar_slam)/launch/ddaf.launch">
    <arg name="converter" value="$(arg converter)"/>
    <arg name="nodelet" value="$(arg nodelet)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
  </include>
  <include if="$(arg slam)" file="$(find radar_slam)/launch/slam.launch">
    <arg name="deskew" value="$(arg deskew)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="nodelet" value="$(arg nodelet)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
  </include>
  <include if="$(arg landmarks)" file="$(find radar_slam)/launch/landmarks.launch">
    <arg name="nodelet" value="$(arg nodelet)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="fixed_frame" value="$(arg landmarks_frame)"/>
    <arg name="trajectory_topic" value="$(arg landmarks_trajectory)"/>
  </include>
  <include if="$(arg rviz)" file="$(find radar_slam)/launch/rviz.launch"/>
</launch>
