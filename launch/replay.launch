<launch>
  <!-- Replay a recording through the same nodes: rosbag play -clock the bag
       (radar/points, odometry, tf, tf_static; /ground_truth/odom for simulated
       ones), and run DDAF and the SLAM on it.
       roslaunch radar_slam replay.launch bag:=$(rospack find radar_slam)/bags/garage_cars1_reflectors_low.bag
       roslaunch radar_slam replay.launch bag:=... nodelet:=true rviz:=true rate:=2 -->
  <arg name="bag" default="$(find radar_slam)/bags/garage_cars1_reflectors_low.bag" doc="the bag to replay (candump_to_bag or simulate_garage output; default: the bundled lap)"/>
  <arg name="rate" default="1.0" doc="rosbag play rate factor"/>
  <arg name="start" default="0.0" doc="seconds into the bag to start at"/>
  <arg name="delay" default="2.0" doc="seconds rosbag play waits after advertising (subscribers connect)"/>
  <arg name="use_sim_time" default="true" doc="run on the bag's /clock"/>
  <arg name="nodelet" default="false" doc="DDAF and SLAM as nodelets in one manager"/>
  <arg name="manager" default="radar_manager" doc="nodelet manager name"/>
  <arg name="converter" default="ddaf" doc="ddaf or closest"/>
  <arg name="scan_timing" default="sweep" doc="sweep or instant"/>
  <arg name="deskew" default="true" doc="SLAM per-beam deskew"/>
  <arg name="slam" default="true" doc="run the SLAM"/>
  <arg name="output_dir" default="" doc="SLAM: write map, trajectory and graph here on shutdown"/>
  <arg name="rviz" default="false" doc="start rviz with config/radar_slam.rviz"/>
  <arg name="keep_alive" default="false" doc="rosbag play -k: keep the player (and so the launch) alive past the bag's end"/>
  <arg name="player_args" default="" doc="more rosbag play options, after the bag: e.g. '--wait-for-subscribers --topics /tf /tf_static odometry radar/points' plays only those topics and starts once each has a subscriber (the nodes are up however long they took to start)"/>
  <arg name="landmarks" default="true" doc="corner-reflector landmarks (radar_landmarks) on ddaf/points"/>
  <arg name="landmarks_frame" default="" doc="frame the landmarks are clustered in (map: SLAM's; empty: odom, the frame of ddaf/points)"/>
  <arg name="landmarks_trajectory" default="" doc="nav_msgs/Path by which every landmark observation is placed again (robot_trajectory: SLAM's; empty: off)"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
  <node unless="$(arg keep_alive)" pkg="rosbag" type="play" name="player" output="screen" required="true"
        args="--clock --quiet -r $(arg rate) -s $(arg start) -d $(arg delay) $(arg bag) $(arg player_args)"/>
  <node if="$(arg keep_alive)" pkg="rosbag" type="play" name="player" output="screen" required="true"
        args="--clock --quiet -k -r $(arg rate) -s $(arg start) -d $(arg delay) $(arg bag) $(arg player_args)"/>

  <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <include file="$(find radar_slam)/launch/ddaf.launch">
    <arg name="converter" value="$(arg converter)"/>
    <arg name="scan_timing" value="$(arg scan_timing)"/>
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
