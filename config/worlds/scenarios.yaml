# The simulator's scenarios (thesis §4.2): the basement garage with two
# configurations of parked cars and three reflector settings (none, at radar
# height, on 1.2 m tripods), the snowy outdoor parking lot, and a larger open
# lot in snow with little structure within the scans' reach (issue 13).
scenarios:
  - name: garage_cars1_noreflectors
    description: garage, parked cars in configuration 1, no corner reflectors
    world: garage.yaml
    cars: config1
    reflectors: none
  - name: garage_cars1_reflectors_low
    description: garage, parked cars in configuration 1, corner reflectors at radar height
    world: garage.yaml
    cars: config1
    reflectors: radar_height
  - name: garage_cars1_reflectors_tripod
    description: garage, parked cars in configuration 1, corner reflectors on 1.2 m tripods
    world: garage.yaml
    cars: config1
    reflectors: tripod
  - name: garage_cars2_noreflectors
    description: garage, parked cars in configuration 2, no corner reflectors
    world: garage.yaml
    cars: config2
    reflectors: none
  - name: garage_cars2_reflectors_low
    description: garage, parked cars in configuration 2, corner reflectors at radar height
    world: garage.yaml
    cars: config2
    reflectors: radar_height
  - name: garage_cars2_reflectors_tripod
    description: garage, parked cars in configuration 2, corner reflectors on 1.2 m tripods
    world: garage.yaml
    cars: config2
    reflectors: tripod
  - name: garage_cars1_moving
    description: garage, parked cars in configuration 1, corner reflectors at radar height, a car and a pedestrian moving
    world: garage.yaml
    cars: config1
    reflectors: radar_height
    movers: traffic
  - name: parking_lot_snow
    description: outdoor parking lot in snow (reference), corner reflectors at radar height
    world: parking_lot.yaml
    cars: default
    reflectors: radar_height
  - name: open_lot_snow
    description: large open lot in snow, few structures within the scans' reach (issue 13), corner reflectors at radar height
    world: open_lot.yaml
    cars: default
    reflectors: radar_height
