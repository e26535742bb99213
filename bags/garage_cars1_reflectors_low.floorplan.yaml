# Ground-truth floor plan of garage_cars1_reflectors_low in the odom frame (origin: base_link at the start pose).
image: garage_cars1_reflectors_low.floorplan.pgm
resolution: 0.050
origin: [-14.000, -11.000, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
