# The outdoor parking lot in snow (thesis §4.2.2, Fig. 4.4): open on three
# sides, a building far to the north, rows of parked cars in the middle, light
# poles, snow banks along the edges and heavy snow clutter.
description: snowy outdoor parking lot
materials: materials.yaml
sensors: sensors.yaml

objects:
  - {name: building, kind: wall, material: concrete, points: [[0, 70], [100, 70]], thickness: 0.3}
  - {name: snow_south, kind: snow_bank, material: snow, z: 0.5, points: [[0, 0], [100, 0], [100, 2.5], [70, 3.5], [40, 2.0], [10, 3.0], [0, 2.5]]}
  - {name: snow_west, kind: snow_bank, material: snow, z: 0.5, points: [[0, 5], [3, 5], [4.5, 30], [2.5, 60], [0, 60]]}
  - {name: snow_east, kind: snow_bank, material: snow, z: 0.5, points: [[100, 5], [100, 60], [97, 60], [95.5, 35], [97.5, 5]]}
  - {name: snow_pile_mid, kind: snow_bank, material: snow, z: 0.5, points: [[82, 29], [85, 28.5], [86, 33], [83, 36], [81.5, 33]]}
  - {name: snow_pile_nw, kind: snow_bank, material: snow, z: 0.5, points: [[20, 52], [30, 51], [32, 55], [22, 56]]}
  - {name: pole_w, kind: pole, material: steel_pole, center: [16.0, 33.0], size: [0.3, 0.3]}
  - {name: pole_m, kind: pole, material: steel_pole, center: [50.0, 48.0], size: [0.3, 0.3]}
  - {name: pole_e, kind: pole, material: steel_pole, center: [90.5, 20.0], size: [0.3, 0.3]}

cars:
  default:
    - {name: car_a01, center: [21.0, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a02, center: [23.6, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a03, center: [26.2, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a04, center: [31.4, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a05, center: [34.0, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a06, center: [36.6, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a07, center: [39.2, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a08, center: [44.4, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a09, center: [47.0, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a10, center: [52.2, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a11, center: [54.8, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a12, center: [57.4, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a13, center: [62.6, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a14, center: [65.2, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a15, center: [70.4, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a16, center: [73.0, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_a17, center: [78.2, 30.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_b01, center: [21.0, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b02, center: [26.2, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b03, center: [28.8, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b04, center: [31.4, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b05, center: [36.6, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b06, center: [39.2, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b07, center: [41.8, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b08, center: [47.0, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b09, center: [49.6, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b10, center: [57.4, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b11, center: [60.0, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b12, center: [65.2, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b13, center: [67.8, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b14, center: [73.0, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b15, center: [75.6, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_b16, center: [78.2, 34.7], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_s01, center: [30.0, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s02, center: [32.6, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s03, center: [35.2, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s04, center: [40.4, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s05, center: [43.0, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s06, center: [48.2, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s07, center: [53.4, 8.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s08, center: [56.0, 8.0], size: [4.5, 1.8], yaw_deg: 90}

reflectors:
  material: reflector_metal
  pattern_half_width_deg: 30.0
  settings:
    none: ~
    radar_height: 0.64
    tripod: 1.2
  placements:
    - {name: reflector_w, position: [16.0, 27.0], yaw_deg: -45, edge: 0.10}
    - {name: reflector_e, position: [80.0, 40.0], yaw_deg: 0, edge: 0.10}
    - {name: reflector_n, position: [50.0, 40.5], yaw_deg: 90, edge: 0.10}

# A counter-clockwise loop around the two middle rows: 189.8 m a lap.
route:
  start: {x: 20.0, y: 22.0, yaw_deg: 0}
  clearance: 0.8
  pieces:
    - {straight: 63.72}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 13.44}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 67.44}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 13.44}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 3.72}
  speed:
    cruise: 2.5
    max_lateral_accel: 2.5
    max_accel: 1.0
    max_decel: 1.5
    standstill_before: 1.0
    standstill_after: 1.0

clutter:
  - {name: clutter, rate_per_cycle: 1.5, min_range: 0.5, max_range: 60.0, rcs_mean_dbsm: -12.0, rcs_sigma_db: 4.0, range_rate_sigma: 0.5}
  # Falling and lying snow: many weak returns, most of them close by.
  - {name: snow, rate_per_cycle: 16.5, min_range: 0.5, max_range: 40.0, mean_range: 8.0, rcs_mean_dbsm: -15.0, rcs_sigma_db: 4.0, range_rate_sigma: 0.3}
