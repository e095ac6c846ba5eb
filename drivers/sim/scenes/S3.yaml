# Built-in scene S3: 12 x 14 m lab: a central island, a side room and a back room; corridors of 1.0 to 1.2 m
# Format: docs/simulator.md. Coordinates in metres, yaw in degrees; the room spans [0, W] x [0, H].
name: S3
description: "12 x 14 m lab: a central island, a side room and a back room; corridors of 1.0 to 1.2 m"
size: [12, 14]
start: [6, 3.6, 0]

walls:
  - {from: [0, 10], to: [5, 10]}
  - {from: [6.2, 10], to: [12, 10]}
  - {from: [3, 0], to: [3, 4]}

furniture:
  - {name: island_1, type: counter, size: [2.4, 0.6, 0.9], pose: [6, 6, 0]}
  - {name: island_2, type: counter, size: [2.4, 0.6, 0.9], pose: [6, 6.6, 0]}
  - {name: shelf_island, type: shelf, size: [0.9, 0.35, 1.5], pose: [7.65, 6.3, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: table_a, type: table, size: [1.6, 0.8, 0.75], pose: [1.5, 6.5, 90]}
  - {name: table_b, type: table, size: [1.2, 0.7, 0.75], pose: [10.2, 2.6, 0]}
  - {name: table_c, type: table, size: [1.2, 0.7, 0.75], pose: [10.3, 7.6, 90]}
  - {name: counter_low, type: counter, size: [2.4, 0.6, 0.9], pose: [7.5, 0.36, 0]}
  - {name: shelf_side, type: shelf, size: [0.9, 0.35, 1.5], pose: [0.23, 1.6, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: side_table, type: table, size: [0.7, 0.7, 0.75], pose: [1.5, 3, 0]}
  - {name: table_d, type: table, size: [1.6, 0.8, 0.75], pose: [2.8, 12.2, 0]}
  - {name: table_e, type: table, size: [1.2, 0.7, 0.75], pose: [9.2, 12.4, 0]}
  - {name: counter_back, type: counter, size: [2, 0.6, 0.9], pose: [6.3, 13.64, 0]}
  - {name: shelf_back, type: shelf, size: [0.9, 0.35, 1.5], pose: [11.77, 12, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: shelf_right, type: shelf, size: [0.9, 0.35, 1.5], pose: [11.77, 5, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: table_f, type: table, size: [1.6, 0.8, 0.75], pose: [5.2, 1.9, 0]}
  - {name: counter_right, type: counter, size: [2, 0.6, 0.9], pose: [11.64, 8.9, 90]}
  - {name: shelf_back2, type: shelf, size: [0.9, 0.35, 1.5], pose: [0.23, 12, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: table_g, type: table, size: [1.2, 0.7, 0.75], pose: [7, 12, 0]}
  - {name: counter_side, type: counter, size: [1.6, 0.6, 0.9], pose: [1.9, 0.36, 0]}
  - {name: shelf_low, type: shelf, size: [0.9, 0.35, 1.5], pose: [11.77, 2, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: chair_1, type: chair, size: [0.45, 0.45, 0.9], pose: [0.85, 6.1, -90]}
  - {name: chair_2, type: chair, size: [0.45, 0.45, 0.9], pose: [0.85, 6.9, -90]}
  - {name: chair_3, type: chair, size: [0.45, 0.45, 0.9], pose: [2.15, 6.5, 90]}
  - {name: chair_4, type: chair, size: [0.45, 0.45, 0.9], pose: [9.9, 2, 0]}
  - {name: chair_5, type: chair, size: [0.45, 0.45, 0.9], pose: [10.5, 2, 0]}
  - {name: chair_6, type: chair, size: [0.45, 0.45, 0.9], pose: [10.95, 7.6, 90]}
  - {name: chair_7, type: chair, size: [0.45, 0.45, 0.9], pose: [2.4, 11.55, 0]}
  - {name: chair_8, type: chair, size: [0.45, 0.45, 0.9], pose: [3.2, 11.55, 0]}
  - {name: chair_9, type: chair, size: [0.45, 0.45, 0.9], pose: [9.2, 11.8, 0]}
  - {name: chair_10, type: chair, size: [0.45, 0.45, 0.9], pose: [1.5, 2.4, 0]}

containers:
  - {name: green bowl, type: bowl, size: [0.18, 0.07], colour: [40, 160, 50], on: counter_low, at: [7.2, 0.48]}
  - {name: red bowl, type: bowl, size: [0.18, 0.07], colour: [200, 30, 30], on: table_b, at: [9.85, 2.45]}
  - {name: blue bowl, type: bowl, size: [0.18, 0.07], colour: [40, 70, 200], on: table_b, at: [10.1, 2.72]}
  - {name: basket, type: basket, size: [0.36, 0.26, 0.14], colour: [150, 110, 60], on: floor, at: [4, 12.9]}

objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: table_c, at: [10.5, 7.9]}
  - {name: tangerine, shape: ellipsoid, size: [0.062, 0.062, 0.052], colour: tangerine, on: table_c, at: [10.45, 7.65]}
  - {name: mandarin orange, shape: sphere, size: [0.07], colour: tangerine, on: table_c, at: [10.2, 7.85]}
  - {name: apple, shape: sphere, size: [0.075], colour: [170, 25, 35], on: table_a, at: [1.75, 6.8]}
  - {name: red pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: red, on: counter_low, at: [6.7, 0.51]}
  - {name: green pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: [30, 130, 40], on: counter_low, at: [7, 0.51]}
  - {name: yellow pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: yellow, on: counter_low, at: [6.85, 0.51]}
  - {name: hot dog, shape: ellipsoid, size: [0.16, 0.045, 0.045], colour: [205, 125, 70], on: island_2, at: [5.4, 6.75], yaw: 90}
  - {name: hamburger, shape: cylinder, size: [0.08, 0.055], colour: [175, 105, 50], on: island_2, at: [5.6, 6.75]}
  - {name: blue mug, shape: cylinder, size: [0.08, 0.095], colour: blue, on: table_d, at: [2.5, 11.95]}
  - {name: white mug, shape: cylinder, size: [0.08, 0.095], colour: white, on: table_d, at: [3.5, 11.95]}
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: [225, 215, 195], on: table_d, at: [2.1, 11.95]}
  - {name: soda can, shape: cylinder, size: [0.066, 0.122], colour: [200, 20, 25], on: table_b, at: [10.4, 2.45], specular: true}
  - {name: bottle, shape: cylinder, size: [0.065, 0.22], colour: [60, 140, 200], on: counter_back, at: [5.8, 13.49], specular: true}
  - {name: lemon, shape: ellipsoid, size: [0.068, 0.055, 0.055], colour: [240, 225, 60], on: side_table, at: [1.65, 3.1]}
  - {name: banana, shape: ellipsoid, size: [0.18, 0.04, 0.035], colour: [230, 210, 60], on: shelf_island, at: [7.7, 6.4], level: 2}
  - {name: toy car, shape: box, size: [0.1, 0.05, 0.04], colour: [30, 90, 200], on: shelf_right, at: [11.72, 5], level: 1}
  - {name: sponge, shape: box, size: [0.09, 0.06, 0.03], colour: [200, 220, 60], on: counter_low, at: [8.2, 0.46]}
  - {name: cereal box, shape: box, size: [0.19, 0.07, 0.28], colour: [220, 180, 40], on: shelf_back, at: [11.72, 12.2], level: 2}
  - {name: tennis ball, shape: sphere, size: [0.067], colour: [200, 230, 50], on: table_e, at: [8.9, 12.25]}

# The human moves the target once, a few seconds after the robot first sees it, to a free table or
# counter top out of the robot's view.
human: {target: orange, mode: after_seen, count: 1, delay_s: 3.0}
