# Sensor models of the simulator: the four radar units of config/tuktuk.yaml
# and the vehicle's wheel-speed and yaw-rate sensors.
radar:
  cycle: 0.072              # s, the documented ARS408 cluster cycle (~14 Hz); a unit may set its own (units[].cycle)
  frame_spacing: 0.00025    # s between the frames of a unit's burst (8-byte frames at 500 kbit/s)
  burst_max: 0.027          # s: a longer cluster list (general and quality frames) is sent faster
  send_quality: true        # Cluster_2_Quality after all general frames (a unit may set its own)
  state_period: 1.0         # s, RadarState and VersionID of each unit (0: none)
  pad_dlc8: false           # pad every frame to DLC 8, as some gateways and loggers do
  units:                    # measurement phase of each unit inside the 72 ms cycle
    - {name: FL, phase_offset: 0.0000}
    - {name: FR, phase_offset: 0.0180}
    - {name: RL, phase_offset: 0.0360}
    - {name: RR, phase_offset: 0.0540}
  fov_deg: 75.0             # half field of view (+-75 deg)
  max_range: 100.0          # m
  min_range: 0.3            # m
  # Radar equation: mean SNR = ref_snr_db + (RCS - ref_rcs_dbsm) - 40 log10(R / ref_range)
  #                 - edge_loss_db (az / fov)^2 - 3 (elevation / elevation_half_width)^2
  ref_snr_db: -3.0
  ref_rcs_dbsm: 10.0
  ref_range: 60.0
  threshold_db: 7.0         # on the faded (Swerling-1) SNR
  edge_loss_db: 6.0
  elevation_half_width_deg: 8.0
  radar_height: 0.64        # m, Table 4.1
  range_cell: 0.4           # m: echoes in one range-azimuth cell merge
  azimuth_cell_deg: 2.0
  max_clusters: 250
  peak_detection: true      # a cell weaker than a neighbouring cell is not a separate detection
  range_sigma: 0.10         # m
  azimuth_sigma_boresight_deg: 0.5
  azimuth_sigma_edge_deg: 1.5
  range_rate_sigma: 0.05    # m/s
  rcs_sigma_db: 1.0
  max_order: 4              # vehicle-wall bounces: ghosts at 2R, 3R and 4R
  vehicle_loss_db: 3.0      # per bounce off the vehicle's own body
  ghost_azimuth_spread_deg: 20.0
  ghosts_per_order: 6.0     # mean ghost echoes per order and glint
  mirror_max_loss_db: 3.0   # surfaces with less reflection loss make mirror images

odometry:
  rate: 50.0                # Hz, SpeedInformation 0x300 then YawRateInformation 0x301
  phase: 0.003              # s into each period
  speed_scale_error: 0.015  # tyre radius error: +1.5 %
  speed_noise_sigma: 0.02   # m/s
  gyro_scale_error: 0.01
  gyro_bias_deg_s: 0.05     # turn-on bias
  gyro_bias_walk_deg_s_sqrt_s: 0.002   # bias random walk
  gyro_noise_sigma_deg_s: 0.25
