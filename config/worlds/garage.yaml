# The basement garage (thesis §4.2.1, Fig. 4.3): about 56 x 32 m, concrete
# walls and columns, the north wall entirely corrugated sheet metal (a square
# wave), a flat metal garage door in the west wall, a central row of columns
# with cars parked beside it, parking bays along the south and north walls,
# corner reflectors in the corners. World frame: x east, y north, metres;
# the ground-truth frame of the outputs is the start pose of the route.
description: Aptiv-like basement garage
materials: materials.yaml
sensors: sensors.yaml

objects:
  - {name: south_wall, kind: wall, material: concrete, points: [[0, 0], [56, 0]], thickness: 0.3}
  - {name: east_wall, kind: wall, material: concrete, points: [[56, 0], [56, 32]], thickness: 0.3}
  - name: north_wall
    kind: corrugated_wall
    material: corrugated_metal
    points: [[56, 32], [0, 32]]
    profile: {period: 0.5, depth: 0.12}   # m, square-wave corrugation
  - {name: west_wall_north, kind: wall, material: concrete, points: [[0, 32], [0, 24]], thickness: 0.3}
  - {name: garage_door, kind: door, material: sheet_metal, points: [[0, 24], [0, 19]], thickness: 0.05}
  - {name: west_wall_south, kind: wall, material: concrete, points: [[0, 19], [0, 0]], thickness: 0.3}
  # Central row of columns.
  - {name: column_c1, kind: column, material: concrete, center: [11.0, 17.25], size: [0.6, 0.6]}
  - {name: column_c2, kind: column, material: concrete, center: [18.5, 17.25], size: [0.6, 0.6]}
  - {name: column_c3, kind: column, material: concrete, center: [26.0, 17.25], size: [0.6, 0.6]}
  - {name: column_c4, kind: column, material: concrete, center: [33.5, 17.25], size: [0.6, 0.6]}
  - {name: column_c5, kind: column, material: concrete, center: [41.0, 17.25], size: [0.6, 0.6]}
  - {name: column_c6, kind: column, material: concrete, center: [48.5, 17.25], size: [0.6, 0.6]}
  # Columns at the ends of the south parking bays.
  - {name: column_s1, kind: column, material: concrete, center: [7.0, 6.0], size: [0.6, 0.6]}
  - {name: column_s2, kind: column, material: concrete, center: [14.0, 6.0], size: [0.6, 0.6]}
  - {name: column_s3, kind: column, material: concrete, center: [21.0, 6.0], size: [0.6, 0.6]}
  - {name: column_s4, kind: column, material: concrete, center: [28.0, 6.0], size: [0.6, 0.6]}
  - {name: column_s5, kind: column, material: concrete, center: [35.0, 6.0], size: [0.6, 0.6]}
  - {name: column_s6, kind: column, material: concrete, center: [42.0, 6.0], size: [0.6, 0.6]}
  - {name: column_s7, kind: column, material: concrete, center: [49.0, 6.0], size: [0.6, 0.6]}

# Parked cars (4.5 x 1.8 m; yaw 90: nose to the south wall; yaw 0: parallel).
cars:
  config1:
    - {name: car_s01, center: [2.5, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s02, center: [9.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s03, center: [11.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s04, center: [16.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s05, center: [23.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s06, center: [25.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s07, center: [30.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s08, center: [37.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s09, center: [39.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s10, center: [46.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s11, center: [48.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s12, center: [53.0, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_n01, center: [12.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_n02, center: [30.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_n03, center: [44.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_c01, center: [14.75, 15.2], size: [4.5, 1.8], yaw_deg: 0}
    - {name: car_c02, center: [29.75, 19.3], size: [4.5, 1.8], yaw_deg: 0}
    - {name: car_c03, center: [37.25, 15.2], size: [4.5, 1.8], yaw_deg: 0}
    - {name: car_c04, center: [44.75, 19.3], size: [4.5, 1.8], yaw_deg: 0}
  config2:
    - {name: car_s01, center: [9.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s02, center: [16.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s03, center: [18.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s04, center: [23.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s05, center: [32.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s06, center: [37.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s07, center: [44.25, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s08, center: [46.75, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_s09, center: [51.5, 2.6], size: [4.5, 1.8], yaw_deg: 90}
    - {name: car_n01, center: [6.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_n02, center: [20.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_n03, center: [22.5, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_n04, center: [38.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_n05, center: [50.0, 29.55], size: [4.5, 1.8], yaw_deg: -90}
    - {name: car_c01, center: [22.25, 19.3], size: [4.5, 1.8], yaw_deg: 0}
    - {name: car_c02, center: [29.75, 15.2], size: [4.5, 1.8], yaw_deg: 0}
    - {name: car_c03, center: [44.75, 15.2], size: [4.5, 1.8], yaw_deg: 0}

# Trihedral corner reflectors: RCS 4 pi a^4 / (3 lambda^2), lambda = 3.9 mm
# (a = 0.1 m: 14.4 dBsm). The setting gives their height (m; ~ for none).
reflectors:
  material: reflector_metal
  pattern_half_width_deg: 30.0
  settings:
    none: ~
    radar_height: 0.64
    tripod: 1.2
  placements:
    - {name: reflector_sw, position: [2.5, 7.5], yaw_deg: 30, edge: 0.10}
    - {name: reflector_se, position: [53.5, 7.0], yaw_deg: 150, edge: 0.10}
    - {name: reflector_ne_a, position: [53.2, 28.6], yaw_deg: -135, edge: 0.08}
    - {name: reflector_ne_b, position: [54.0, 28.0], yaw_deg: -135, edge: 0.08}
    - {name: reflector_mid, position: [22.25, 17.25], yaw_deg: -90, edge: 0.10}

# Moving objects (a scenario selects a set by name): a rigid outline
# (size: [length, width] in m, heading along its travel) driven along a path
# at a constant speed (m/s), back and forth (or round, loop: true), from
# start_delay s after the run starts. They keep 0.2 m from every static
# surface and the route's clearance from the route.
movers:
  traffic:
    # A car driving up and down the south aisle between the route and the central row.
    - {name: moving_car, kind: car, material: car, size: [4.5, 1.8], speed: 3.0, path: [[16.0, 12.5], [42.0, 12.5]]}
    # A pedestrian walking to and fro between the central row and the north lane.
    - {name: pedestrian, kind: pedestrian, material: pedestrian, size: [0.5, 0.4], z: 1.0, speed: 1.4,
       path: [[18.0, 21.5], [30.0, 23.5], [40.0, 21.5]]}

# A counter-clockwise loop around the central row: 90 deg turns of radius
# 3.5 m with 1.5 m clothoid transitions; 120.8 m a lap.
route:
  start: {x: 12.0, y: 9.0, yaw_deg: 0}
  clearance: 0.8            # m: half the vehicle's width
  pieces:
    - {straight: 35.22}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 7.94}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 38.44}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 7.94}
    - {turn_deg: 90, radius: 3.5, transition: 1.5}
    - {straight: 3.22}
  speed:
    cruise: 2.5             # m/s, the default of --speed
    max_lateral_accel: 2.5  # m/s^2: turns are taken slower at higher speeds
    max_accel: 1.0
    max_decel: 1.5
    standstill_before: 1.0  # s at rest before leaving and after arriving
    standstill_after: 1.0

# False alarms per unit cycle not tied to an object (ceiling pipes, lamps, noise).
clutter:
  - {name: clutter, rate_per_cycle: 2.0, min_range: 0.5, max_range: 60.0, rcs_mean_dbsm: -12.0, rcs_sigma_db: 4.0, range_rate_sigma: 0.5}
