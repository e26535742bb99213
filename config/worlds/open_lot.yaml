# A larger open space (issue 13): a 170 m x 120 m snowy lot with little in the
# radars' reach. Along most of the 319 m route only light poles, 6 m off it
# (four 25 m apart on the south side, four around the rest), and four parked
# cars come within the 12 m the DDAF scans keep; a warehouse 29 m north of the
# route and the lot's edges lie beyond it. A kiosk, a snow bank along part of
# the north side and a snow pile give the other sides one feature each. Heavy
# snow clutter, as in parking_lot.yaml.
description: large open snowy lot, few structures in range
materials: materials.yaml
sensors: sensors.yaml

objects:
  - {name: warehouse, kind: wall, material: concrete, points: [[0, 110], [170, 110]], thickness: 0.3}
  - {name: snow_north, kind: snow_bank, material: snow, z: 0.5, points: [[60, 88.5], [100, 88.0], [100, 90.5], [60, 91.0]]}
  - {name: snow_pile_east, kind: snow_bank, material: snow, z: 0.5, points: [[150, 50], [153, 49.5], [154, 54], [151, 56.5], [149.5, 53]]}
  - {name: kiosk, kind: column, material: concrete, center: [39.0, 56.0], size: [3.0, 2.5], yaw_deg: 0}
  - {name: pole_s1, kind: pole, material: steel_pole, center: [45.0, 24.0], size: [0.3, 0.3]}
  - {name: pole_s2, kind: pole, material: steel_pole, center: [70.0, 24.0], size: [0.3, 0.3]}
  - {name: pole_s3, kind: pole, material: steel_pole, center: [95.0, 24.0], size: [0.3, 0.3]}
  - {name: pole_s4, kind: pole, material: steel_pole, center: [120.0, 24.0], size: [0.3, 0.3]}
  - {name: pole_n1, kind: pole, material: steel_pole, center: [125.0, 87.0], size: [0.3, 0.3]}
  - {name: pole_n2, kind: pole, material: steel_pole, center: [50.0, 87.0], size: [0.3, 0.3]}
  - {name: pole_e1, kind: pole, material: steel_pole, center: [147.0, 70.0], size: [0.3, 0.3]}
  - {name: pole_w1, kind: pole, material: steel_pole, center: [23.0, 40.0], size: [0.3, 0.3]}

cars:
  default:
    - {name: car_s1, center: [80.0, 37.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s2, center: [82.6, 37.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s3, center: [88.0, 37.0], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_n1, center: [110.0, 74.0], size: [4.5, 1.8], yaw_deg: 90}

reflectors:
  material: reflector_metal
  pattern_half_width_deg: 30.0
  settings:
    none: ~
    radar_height: 0.64
    tripod: 1.2
  placements:
    - {name: reflector_s, position: [60.0, 25.0], yaw_deg: 90, edge: 0.10}
    - {name: reflector_e, position: [147.0, 40.0], yaw_deg: 180, edge: 0.10}
    - {name: reflector_n, position: [90.0, 87.0], yaw_deg: -90, edge: 0.10}

# A counter-clockwise loop: 100 m east, 40 m north, 100 m west, 40 m south.
route:
  start: {x: 30.0, y: 30.0, yaw_deg: 0}
  clearance: 0.8
  pieces:
    - {straight: 96.0}
    - {turn_deg: 90, radius: 5.0, transition: 2.0}
    - {straight: 40.0}
    - {turn_deg: 90, radius: 5.0, transition: 2.0}
    - {straight: 100.0}
    - {turn_deg: 90, radius: 5.0, transition: 2.0}
    - {straight: 40.0}
    - {turn_deg: 90, radius: 5.0, transition: 2.0}
    - {straight: 4.0}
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
