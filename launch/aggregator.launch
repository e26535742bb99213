<launch>
  <!-- The CAN-to-PointCloud aggregator on its own.
       Live:    roslaunch radar_slam aggregator.launch
       Replay:  roslaunch radar_slam aggregator.launch candump_file:=/path/lap.candump
       Nodelet: roslaunch radar_slam aggregator.launch nodelet:=true -->
  <arg name="config" default="$(find radar_slam)/config/tuktuk.yaml" doc="vehicle configuration (radar mounting, CAN, timing)"/>
  <arg name="candump_file" default="" doc="replay this candump -l log instead of reading SocketCAN"/>
  <arg name="realtime" default="true" doc="pace a replay by the log timestamps"/>
  <arg name="replay_rate" default="1.0" doc="replay speed factor"/>
  <arg name="loop" default="false" doc="start the log again when it ends"/>
  <arg name="nodelet" default="false" doc="load as radar_slam/CanAggregatorNodelet in a manager"/>
  <arg name="manager" default="radar_manager" doc="nodelet manager name"/>
  <arg name="start_manager" default="true" doc="start the nodelet manager here (nodelet:=true)"/>
  <arg name="with_ekf" default="true" doc="also run the odometry EKF (vehicle/twist -> odometry, tf odom->base_link)"/>
  <arg name="radar_velocity" default="false" doc="also run radar_ego_motion (radar/points -> radar/ego_twist) and fuse it in the EKF"/>

  <group unless="$(arg nodelet)">
    <node pkg="radar_slam" type="can_aggregator" name="can_aggregator" output="screen">
      <param name="config" value="$(arg config)"/>
      <param name="candump_file" value="$(arg candump_file)"/>
      <param name="realtime" value="$(arg realtime)"/>
      <param name="replay_rate" value="$(arg replay_rate)"/>
      <param name="loop" value="$(arg loop)"/>
    </node>
    <node if="$(arg with_ekf)" pkg="radar_slam" type="odometry_ekf" name="odometry_ekf" output="screen">
      <param name="use_radar_velocity" value="$(arg radar_velocity)"/>
    </node>
    <node if="$(arg radar_velocity)" pkg="radar_slam" type="radar_ego_motion" name="radar_ego_motion" output="screen">
      <param name="config" value="$(arg config)"/>
    </node>
  </group>

  <group if="$(arg nodelet)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
    <node pkg="nodelet" type="nodelet" name="can_aggregator" args="load radar_slam/CanAggregatorNodelet $(arg manager)" output="screen">
      <param name="config" value="$(arg config)"/>
      <param name="candump_file" value="$(arg candump_file)"/>
      <param name="realtime" value="$(arg realtime)"/>
      <param name="replay_rate" value="$(arg replay_rate)"/>
      <param name="loop" value="$(arg loop)"/>
    </node>
    <node if="$(arg with_ekf)" pkg="nodelet" type="nodelet" name="odometry_ekf" args="load radar_slam/EkfNodelet $(arg manager)" output="screen">
      <param name="use_radar_velocity" value="$(arg radar_velocity)"/>
    </node>
    <node if="$(arg radar_velocity)" pkg="nodelet" type="nodelet" name="radar_ego_motion" args="load radar_slam/EgoMotionNodelet $(arg manager)" output="screen">
      <param name="config" value="$(arg config)"/>
    </node>
  </group>
</launch>
