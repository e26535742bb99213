<launch>
  <!-- rviz with the shipped configuration: raw radar points coloured by RCS,
       the DDAF scan and its points, the SLAM map and trajectory, odometry,
       ground truth (simulated recordings) and tf. -->
  <arg name="config" default="$(find radar_slam)/config/radar_slam.rviz" doc="rviz configuration"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" required="false" output="screen"/>
</launch>
