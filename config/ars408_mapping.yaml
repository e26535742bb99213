# Which signals of the DBC mean what, so another radar needs a DBC and a file
# like this one, not code. Signal names refer to config/ars408.dbc.
# Units are those the DBC declares; `scale` multiplies into SI where needed.

# Radar messages carry the sensor id in CAN-id bits [sensor_id_shift,
# sensor_id_shift + sensor_id_bits): id = base + (sensor_id << 4) for ARS408.
sensor_id_shift: 4
sensor_id_bits: 3

# The status frame opens a unit's cycle and announces how many detection
# frames follow (the sum of count_signals).
cycle_start:
  message: Cluster_0_Status
  count_signals: [Cluster_NofClustersNear, Cluster_NofClustersFar]
  counter_signal: Cluster_MeasCounter

detection:
  message: Cluster_1_General
  id_signal: Cluster_ID
  # position: cartesian (x, y in the sensor frame) or polar (range, azimuth)
  position: cartesian
  x: Cluster_DistLong          # m
  y: Cluster_DistLat           # m, positive left
  # range_rate: from_velocity (project vx, vy on the line of sight) or a
  # radial-velocity signal given as `range_rate: NAME`
  velocity_x: Cluster_VrelLong # m/s
  velocity_y: Cluster_VrelLat  # m/s
  rcs: Cluster_RCS             # dBsm
  dyn_prop: Cluster_DynProp

# Optional per-detection quality frame. When `per_cycle` is true a cycle also
# waits for one quality frame per detection before it closes.
quality:
  message: Cluster_2_Quality
  id_signal: Cluster_ID
  per_cycle: false
  dist_long_rms: Cluster_DistLong_rms
  dist_lat_rms: Cluster_DistLat_rms
  vrel_long_rms: Cluster_VrelLong_rms
  vrel_lat_rms: Cluster_VrelLat_rms
  pdh0: Cluster_Pdh0
  ambig_state: Cluster_AmbigState
  invalid_state: Cluster_InvalidState

# Vehicle motion frames on the same bus (not per sensor).
vehicle:
  speed:
    message: SpeedInformation
    signal: RadarDevice_Speed          # m/s
    direction_signal: RadarDevice_SpeedDirection
    backward_value: 2                  # direction value meaning reverse
  yaw_rate:
    message: YawRateInformation
    signal: RadarDevice_YawRate        # deg/s, positive counter-clockwise
    scale: 0.017453292519943295        # deg/s -> rad/s
