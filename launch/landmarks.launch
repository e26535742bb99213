<launch>
  <!-- Corner-reflector landmarks from ddaf/points (run ddaf.launch too).
       roslaunch radar_slam landmarks.launch                 as a node
       roslaunch radar_slam landmarks.launch nodelet:=true manager:=radar_manager start_manager:=false -->
  <arg name="nodelet" default="false" doc="load as radar_slam/LandmarksNodelet"/>
  <arg name="manager" default="radar_manager" doc="nodelet manager"/>
  <arg name="start_manager" default="true" doc="start the nodelet manager here (nodelet:=true)"/>
  <arg name="min_mean_rcs" default="12.0" doc="mean RCS a landmark cluster needs [dBsm]"/>
  <arg name="max_blocked_views" default="0.6" doc="a cluster with more than this fraction of its lines of sight blocked is a mirror image behind a surface; 1: the sight gate off"/>
  <arg name="fixed_frame" default="" doc="cluster in this frame (map: SLAM's corrected frame); empty: the frame of ddaf/points (odom)"/>
  <arg name="trajectory_topic" default="" doc="place every landmark observation again by this nav_msgs/Path (robot_trajectory: SLAM's, so the landmarks follow loop closures); empty: off"/>

  <node unless="$(arg nodelet)" pkg="radar_slam" type="radar_landmarks" name="radar_landmarks" output="screen">
    <param name="min_mean_rcs" value="$(arg min_mean_rcs)"/>
    <param name="max_blocked_views" value="$(arg max_blocked_views)"/>
    <param name="fixed_frame" value="$(arg fixed_frame)"/>
    <param name="trajectory_topic" value="$(arg trajectory_topic)"/>
  </node>
  <group if="$(arg nodelet)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
    <node pkg="nodelet" type="nodelet" name="radar_landmarks" args="load radar_slam/LandmarksNodelet $(arg manager)" output="screen">
      <param name="min_mean_rcs" value="$(arg min_mean_rcs)"/>
      <param name="max_blocked_views" value="$(arg max_blocked_views)"/>
    <param name="max_blocked_views" value="$(arg max_blocked_views)"/>
      <param name="fixed_frame" value="$(arg fixed_frame)"/>
      <param name="trajectory_topic" value="$(arg trajectory_topic)"/>
    </node>
  </group>
</launch>
