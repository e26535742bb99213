<launch>
  <!-- The radar-to-LaserScan converter (DDAF by default) on its own.
       roslaunch radar_slam ddaf.launch                      as a node
       roslaunch radar_slam ddaf.launch nodelet:=true manager:=radar_manager start_manager:=false
                                                             into a running nodelet manager -->
  <arg name="converter" default="ddaf" doc="ddaf or closest (thesis Algorithm 1)"/>
  <arg name="scan_timing" default="sweep" doc="sweep (time_increment = scan_time / N) or instant (0)"/>
  <arg name="buffer_size" default="20" doc="DDAF buffer [clouds]"/>
  <arg name="angular_resolution" default="2.0" doc="sector width [deg]"/>
  <arg name="bin_length" default="0.5" doc="radial bin length [m]"/>
  <arg name="max_range" default="12.0" doc="max binned range [m]"/>
  <arg name="lnib" default="2" doc="least number of detections in the chosen bin"/>
  <arg name="min_rcs" default="-64.0" doc="weaker detections are not binned [dBsm]; -64, the ARS408's lowest: all are"/>
  <arg name="nodelet" default="false" doc="load as radar_slam/DdafNodelet"/>
  <arg name="manager" default="radar_manager" doc="nodelet manager"/>
  <arg name="start_manager" default="true" doc="start the nodelet manager here (nodelet:=true)"/>

  <arg name="params" value="{converter: $(arg converter), scan_timing: $(arg scan_timing), buffer_size: $(arg buffer_size), angular_resolution: $(arg angular_resolution), bin_length: $(arg bin_length), max_range: $(arg max_range), lnib: $(arg lnib), min_rcs: $(arg min_rcs)}"/>

  <node unless="$(arg nodelet)" pkg="radar_slam" type="ddaf" name="ddaf" output="screen">
    <rosparam subst_value="true">$(arg params)</rosparam>
  </node>
  <group if="$(arg nodelet)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
    <node pkg="nodelet" type="nodelet" name="ddaf" args="load radar_slam/DdafNodelet $(arg manager)" output="screen">
      <rosparam subst_value="true">$(arg params)</rosparam>
    </node>
  </group>
</launch>
