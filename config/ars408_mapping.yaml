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

# Optional per-detection quality frame, sent after all detection frames of the
# cycle by a unit whose SendQuality is on (either order is accepted). `expect`:
#   auto    learned per unit: from RadarState's send_quality when the unit sends
#           it, else from whether its last cycle carried quality frames; a
#           cycle of a unit that sends quality waits for one per detection
#   always  every cycle waits for its quality frames (closes short at timeout)
#   never   a cycle closes at its last detection (later quality is rejected)
quality:
  message: Cluster_2_Quality
  id_signal: Cluster_ID
  expect: auto
  dist_long_rms: Cluster_DistLong_rms
  dist_lat_rms: Cluster_DistLat_rms
  vrel_long_rms: Cluster_VrelLong_rms
  vrel_lat_rms: Cluster_VrelLat_rms
  pdh0: Cluster_Pdh0
  ambig_state: Cluster_AmbigState
  invalid_state: Cluster_InvalidState

# The unit's state, about once a second: its output type (the value that
# means "clusters" is cluster_output_type; any other is reported as an ERROR),
# SendQuality, faults. Optional; decoded per unit onto /diagnostics.
radar_state:
  message: RadarState
  cluster_output_type: 2
  signals:
    output_type: RadarState_OutputTypeCfg
    send_quality: RadarState_SendQualityCfg
    send_ext_info: RadarState_SendExtInfoCfg
    max_distance: RadarState_MaxDistanceCfg
    sensor_id: RadarState_SensorID
    motion_rx: RadarState_MotionRxState
    sort_index: RadarState_SortIndex
    radar_power: RadarState_RadarPowerCfg
    rcs_threshold: RadarState_RCS_Threshold
    ctrl_relay: RadarState_CtrlRelayCfg
    nvm_read: RadarState_NVMReadStatus
    nvm_write: RadarState_NVMwriteStatus
    persistent_error: RadarState_Persistent_Error
    interference: RadarState_Interference
    temperature_error: RadarState_Temperature_Error
    temporary_error: RadarState_Temporary_Error
    voltage_error: RadarState_Voltage_Error

version:
  message: VersionID
  signals:
    major: Version_MajorRelease
    minor: Version_MinorRelease
    patch: Version_PatchLevel
    extended_range: Version_ExtendedRange
    country_code: Version_CountryCode

# Sent TO a unit by radar_configure (never by the nodes): each field with its
# _valid bit.
configuration:
  message: RadarConfiguration
  signals:
    sensor_id: RadarCfg_SensorID
    sensor_id_valid: RadarCfg_SensorID_valid
    output_type: RadarCfg_OutputType
    output_type_valid: RadarCfg_OutputType_valid
    send_quality: RadarCfg_SendQuality
    send_quality_valid: RadarCfg_SendQuality_valid
    send_ext_info: RadarCfg_SendExtInfo
    send_ext_info_valid: RadarCfg_SendExtInfo_valid
    max_distance: RadarCfg_MaxDistance
    max_distance_valid: RadarCfg_MaxDistance_valid
    rcs_threshold: RadarCfg_RCS_Threshold
    rcs_threshold_valid: RadarCfg_RCS_Threshold_valid
    radar_power: RadarCfg_RadarPower
    radar_power_valid: RadarCfg_RadarPower_valid
    sort_index: RadarCfg_SortIndex
    sort_index_valid: RadarCfg_SortIndex_valid
    store_in_nvm: RadarCfg_StoreInNVM
    store_in_nvm_valid: RadarCfg_StoreInNVM_valid

# Messages of the other output type: frames at these ids mean the unit is in
# object mode; they are counted (object_list_frame), not decoded.
object_list:
  messages: [Obj_0_Status, Obj_1_General, Obj_2_Quality, Obj_3_Extended]

# Vehicle motion frames: the units' inputs. With per_sensor the vehicle sends
# one copy per sensor id (base + 0x10 * id), all describing the same motion;
# the aggregator reads one copy (aggregation.vehicle_sensor_id in the vehicle
# configuration) and counts the others as vehicle_copy_ignored.
vehicle:
  per_sensor: true
  speed:
    message: SpeedInformation
    signal: RadarDevice_Speed          # m/s
    direction_signal: RadarDevice_SpeedDirection
    backward_value: 2                  # direction value meaning reverse
  yaw_rate:
    message: YawRateInformation
    signal: RadarDevice_YawRate        # deg/s, positive counter-clockwise
    scale: 0.017453292519943295        # deg/s -> rad/s
