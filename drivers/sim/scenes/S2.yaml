# Built-in scene S2: 6 x 12 m lab in two halves joined by a 1.15 m door, moderate clutter
# Format: docs/simulator.md. Coordinates in metres, yaw in degrees; the room spans [0, W] x [0, H].
name: S2
description: "6 x 12 m lab in two halves joined by a 1.15 m door, moderate clutter"
size: [6, 12]
start: [3, 1.5, 90]

walls:
  - {from: [0, 6], to: [4.8, 6]}

furniture:
  - {name: counter_1, type: counter, size: [2, 0.6, 0.9], pose: [0.36, 2.5, 90]}
  - {name: table_1, type: table, size: [1.2, 0.7, 0.75], pose: [3.2, 3.6, 0]}
  - {name: shelf_1, type: shelf, size: [0.9, 0.35, 1.5], pose: [5.77, 1.2, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: side_table, type: table, size: [0.7, 0.7, 0.75], pose: [5.5, 4.8, 0]}
  - {name: table_2, type: table, size: [1.6, 0.8, 0.75], pose: [2, 8.2, 0]}
  - {name: counter_2, type: counter, size: [2, 0.6, 0.9], pose: [4, 11.64, 0]}
  - {name: shelf_2, type: shelf, size: [0.9, 0.35, 1.5], pose: [0.23, 10.6, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: table_3, type: table, size: [1.2, 0.7, 0.75], pose: [4.9, 8.6, 90]}
  - {name: chair_1, type: chair, size: [0.45, 0.45, 0.9], pose: [2.9, 2.95, 0]}
  - {name: chair_2, type: chair, size: [0.45, 0.45, 0.9], pose: [3.5, 2.95, 0]}
  - {name: chair_3, type: chair, size: [0.45, 0.45, 0.9], pose: [3.2, 4.25, 180]}
  - {name: chair_4, type: chair, size: [0.45, 0.45, 0.9], pose: [1.5, 7.5, 0]}
  - {name: chair_5, type: chair, size: [0.45, 0.45, 0.9], pose: [2.5, 7.5, 0]}
  - {name: chair_6, type: chair, size: [0.45, 0.45, 0.9], pose: [1.5, 8.95, 180]}
  - {name: chair_7, type: chair, size: [0.45, 0.45, 0.9], pose: [4.2, 8.6, -90]}

containers:
  - {name: green bowl, type: bowl, size: [0.18, 0.07], colour: [40, 160, 50], on: counter_1, at: [0.24, 3.3]}
  - {name: blue bowl, type: bowl, size: [0.18, 0.07], colour: [40, 70, 200], on: counter_2, at: [3.25, 11.52]}
  - {name: red bowl, type: bowl, size: [0.18, 0.07], colour: [200, 30, 30], on: counter_2, at: [3.5, 11.52]}
  - {name: basket, type: basket, size: [0.36, 0.26, 0.14], colour: [150, 110, 60], on: floor, at: [5.3, 10.4]}

objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: table_2, at: [2.55, 8.4]}
  - {name: tangerine, shape: ellipsoid, size: [0.062, 0.062, 0.052], colour: tangerine, on: table_2, at: [2.35, 8.35]}
  - {name: mandarin orange, shape: sphere, size: [0.07], colour: tangerine, on: table_2, at: [2.6, 8.15]}
  - {name: apple, shape: sphere, size: [0.075], colour: [170, 25, 35], on: table_1, at: [3.5, 3.75]}
  - {name: red pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: red, on: counter_1, at: [0.24, 2.8]}
  - {name: green pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: [30, 130, 40], on: counter_1, at: [0.24, 3.1]}
  - {name: yellow pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: yellow, on: counter_1, at: [0.24, 2.95]}
  - {name: soda can, shape: cylinder, size: [0.066, 0.122], colour: [200, 20, 25], on: counter_1, at: [0.24, 2.5], specular: true}
  - {name: hot dog, shape: ellipsoid, size: [0.16, 0.045, 0.045], colour: [205, 125, 70], on: table_3, at: [4.7, 8.35], yaw: 90}
  - {name: hamburger, shape: cylinder, size: [0.08, 0.055], colour: [175, 105, 50], on: table_3, at: [4.7, 8.55]}
  - {name: blue mug, shape: cylinder, size: [0.08, 0.095], colour: blue, on: counter_2, at: [4.1, 11.52]}
  - {name: white mug, shape: cylinder, size: [0.08, 0.095], colour: white, on: side_table, at: [5.33, 4.95]}
  - {name: bottle, shape: cylinder, size: [0.065, 0.22], colour: [60, 140, 200], on: counter_2, at: [4.7, 11.54], specular: true}
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: [225, 215, 195], on: side_table, at: [5.5, 4.65]}
  - {name: lemon, shape: ellipsoid, size: [0.068, 0.055, 0.055], colour: [240, 225, 60], on: side_table, at: [5.65, 4.9]}
  - {name: banana, shape: ellipsoid, size: [0.18, 0.04, 0.035], colour: [230, 210, 60], on: shelf_1, at: [5.72, 1.4], level: 2}
  - {name: toy car, shape: box, size: [0.1, 0.05, 0.04], colour: [30, 90, 200], on: shelf_2, at: [0.28, 10.7], level: 2}
  - {name: sponge, shape: box, size: [0.09, 0.06, 0.03], colour: [200, 220, 60], on: table_2, at: [1.5, 8]}

# The human moves the target once, a few seconds after the robot first sees it, to a free table or
# counter top out of the robot's view.
human: {target: orange, mode: after_seen, count: 1, delay_s: 3.0}
