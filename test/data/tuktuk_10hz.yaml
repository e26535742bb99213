# A copy of config/tuktuk.yaml at a 10 Hz aggregation cycle (test/launch/ddaf_scan_time.test).
# radar_slam vehicle configuration: the Aptiv "tuk-tuk" of the thesis.
#
# Radar mounting: thesis Table 4.1, kept VERBATIM in the thesis's Vehicle
# Coordinate System (VCS), which uses NED axes (x forward, y right, z down),
# origin at the front bumper, angles in degrees.
#
# Conversion to REP-103 base_link (x forward, y left, z up), done at load time
# by radar_slam::nedToFlu() and tested in test/core/test_config.cpp:
#     x_flu = x,  y_flu = -y,  z_flu = -z,  yaw_flu = -yaw_ned  (wrapped to ±180°)
# giving boresights FL +51.0°, FR -50.5°, RL +161.5°, RR -164.0°.
# "pitch 180°" is read as the z-up sensor frame against the z-down VCS, not as
# a literal pitch (which would point FL to the rear right). Each sensor reports
# in its own REP-103 frame: x along the boresight, y (positive) to its left.
frames:
  base_link: base_link
  odom: odom
  map: map

protocol:
  dbc: ../../config/ars408.dbc     # relative to this file
  mapping: ../../config/ars408_mapping.yaml

aggregation:
  rate: 10.0            # Hz: test_ddaf_scan_time checks that the ddaf node publishes at this cycle
  cycle_timeout: 0.060  # s, a unit cycle still open this long after its status frame is closed (short if detections are missing); below the ~72 ms ARS408 cycle
  silent_after: 0.5     # s without a cycle before a unit is reported silent
  vehicle_speed_timeout: 0.2   # s, a yaw-rate frame pairs with a speed frame at most this old
  quality_wait: 0.010   # s, until it is known whether a unit sends quality frames, a cycle whose detections are in waits this long for the first one
  vehicle_sensor_id: auto      # which copy of the per-sensor vehicle frames (0x300/0x301 + 0x10*id) to read: auto (the first seen, while it keeps coming) or 0..7

units:
  #     Table 4.1:  x [m]   y [m]   z [m]   Pitch  Roll  Yaw
  - name: FL
    index: 0
    frame_id: radar_fl
    can_interface: can0
    sensor_id: 0
    latency: 0.010      # s, status-frame receive time minus measurement time
    vcs_ned: {x: -0.24, y: -0.45, z: -0.64, pitch_deg: 180.0, roll_deg: 0.0, yaw_deg: 309.0}
  - name: FR
    index: 1
    frame_id: radar_fr
    can_interface: can0
    sensor_id: 1
    latency: 0.010
    vcs_ned: {x: -0.24, y: 0.45, z: -0.64, pitch_deg: 180.0, roll_deg: 0.0, yaw_deg: 50.5}
  - name: RL
    index: 2
    frame_id: radar_rl
    can_interface: can0
    sensor_id: 2
    latency: 0.010
    vcs_ned: {x: -2.11, y: -0.37, z: -0.64, pitch_deg: 180.0, roll_deg: 0.0, yaw_deg: 198.5}
  - name: RR
    index: 3
    frame_id: radar_rr
    can_interface: can0
    sensor_id: 3
    latency: 0.010
    vcs_ned: {x: -2.11, y: 0.37, z: -0.64, pitch_deg: 180.0, roll_deg: 0.0, yaw_deg: 164.0}
