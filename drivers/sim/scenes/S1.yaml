# Built-in scene S1: 8 x 8 m lab, sparse furniture, wide corridors
# Format: docs/simulator.md. Coordinates in metres, yaw in degrees; the room spans [0, W] x [0, H].
name: S1
description: "8 x 8 m lab, sparse furniture, wide corridors"
size: [8, 8]
start: [4, 3.5, 90]

walls: []

furniture:
  - {name: table_1, type: table, size: [1.2, 0.7, 0.75], pose: [2, 6.2, 0]}
  - {name: table_2, type: table, size: [1.2, 0.7, 0.75], pose: [5.8, 5.6, 90]}
  - {name: side_table, type: table, size: [0.7, 0.7, 0.75], pose: [1, 2, 0]}
  - {name: counter_1, type: counter, size: [2, 0.6, 0.9], pose: [4.2, 0.36, 0]}
  - {name: shelf_1, type: shelf, size: [0.9, 0.35, 1.5], pose: [7.77, 2.6, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: chair_1, type: chair, size: [0.45, 0.45, 0.9], pose: [1.6, 5.5, 0]}
  - {name: chair_2, type: chair, size: [0.45, 0.45, 0.9], pose: [2.4, 5.5, 0]}
  - {name: chair_3, type: chair, size: [0.45, 0.45, 0.9], pose: [1.6, 6.95, 180]}
  - {name: chair_4, type: chair, size: [0.45, 0.45, 0.9], pose: [6.55, 5.3, 90]}

containers:
  - {name: red bowl, type: bowl, size: [0.18, 0.07], colour: [200, 30, 30], on: table_1, at: [2.3, 6.08]}
  - {name: blue bowl, type: bowl, size: [0.18, 0.07], colour: [40, 70, 200], on: table_1, at: [2.4, 6.35]}
  - {name: green bowl, type: bowl, size: [0.18, 0.07], colour: [40, 160, 50], on: counter_1, at: [3.97, 0.44]}
  - {name: basket, type: basket, size: [0.36, 0.26, 0.14], colour: [150, 110, 60], on: floor, at: [6.8, 1]}

objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: table_1, at: [1.65, 6.02]}
  - {name: apple, shape: sphere, size: [0.075], colour: [170, 25, 35], on: table_1, at: [2, 6.35]}
  - {name: tangerine, shape: ellipsoid, size: [0.062, 0.062, 0.052], colour: tangerine, on: table_1, at: [1.62, 6.25]}
  - {name: mandarin orange, shape: sphere, size: [0.07], colour: tangerine, on: table_1, at: [1.85, 6.05]}
  - {name: hot dog, shape: ellipsoid, size: [0.16, 0.045, 0.045], colour: [205, 125, 70], on: table_2, at: [6, 5.65], yaw: 90}
  - {name: hamburger, shape: cylinder, size: [0.08, 0.055], colour: [175, 105, 50], on: table_2, at: [6, 5.85]}
  - {name: red pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: red, on: counter_1, at: [3.5, 0.48]}
  - {name: green pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: [30, 130, 40], on: counter_1, at: [3.8, 0.48]}
  - {name: yellow pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: yellow, on: counter_1, at: [3.65, 0.48]}
  - {name: soda can, shape: cylinder, size: [0.066, 0.122], colour: [200, 20, 25], on: counter_1, at: [4.2, 0.46], specular: true}
  - {name: bottle, shape: cylinder, size: [0.065, 0.22], colour: [60, 140, 200], on: counter_1, at: [5, 0.51], specular: true}
  - {name: blue mug, shape: cylinder, size: [0.08, 0.095], colour: blue, on: side_table, at: [0.85, 2.15]}
  - {name: white mug, shape: cylinder, size: [0.08, 0.095], colour: white, on: side_table, at: [1.15, 2.15]}
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: [225, 215, 195], on: side_table, at: [1.15, 1.85]}
  - {name: banana, shape: ellipsoid, size: [0.18, 0.04, 0.035], colour: [230, 210, 60], on: shelf_1, at: [7.72, 2.8], level: 2}
  - {name: toy car, shape: box, size: [0.1, 0.05, 0.04], colour: [30, 90, 200], on: shelf_1, at: [7.72, 2.4], level: 2}
  - {name: sponge, shape: box, size: [0.09, 0.06, 0.03], colour: [200, 220, 60], on: shelf_1, at: [7.72, 2.6], level: 3}
  - {name: lemon, shape: ellipsoid, size: [0.068, 0.055, 0.055], colour: [240, 225, 60], on: side_table, at: [0.85, 1.85]}

# The human moves the target once, a few seconds after the robot first sees it, to a free table or
# counter top out of the robot's view.
human: {target: orange, mode: after_seen, count: 1, delay_s: 3.0}
