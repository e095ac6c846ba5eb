# Built-in scene S4: 12 x 14 m lab, dense: benches and shelves with 0.62 to 0.65 m passages, narrow doors
# Format: docs/simulator.md. Coordinates in metres, yaw in degrees; the room spans [0, W] x [0, H].
name: S4
description: "12 x 14 m lab, dense: benches and shelves with 0.62 to 0.65 m passages, narrow doors"
size: [12, 14]
start: [1.2, 1.2, 0]

walls:
  - {from: [4, 0], to: [4, 3.2]}
  - {from: [0, 9.5], to: [3, 9.5]}
  - {from: [3.65, 9.5], to: [8.5, 9.5]}
  - {from: [9.15, 9.5], to: [12, 9.5]}

furniture:
  - {name: bench_1a, type: table, size: [1.6, 0.7, 0.75], pose: [6, 2.2, 0]}
  - {name: bench_1b, type: table, size: [1.6, 0.7, 0.75], pose: [8.22, 2.2, 0]}
  - {name: bench_2a, type: table, size: [1.6, 0.7, 0.75], pose: [6, 3.55, 0]}
  - {name: bench_2b, type: table, size: [1.6, 0.7, 0.75], pose: [8.22, 3.55, 0]}
  - {name: bench_3a, type: table, size: [1.6, 0.7, 0.75], pose: [6, 4.9, 0]}
  - {name: bench_3b, type: table, size: [1.6, 0.7, 0.75], pose: [8.22, 4.9, 0]}
  - {name: bench_4a, type: table, size: [1.6, 0.7, 0.75], pose: [6, 6.25, 0]}
  - {name: bench_4b, type: table, size: [1.6, 0.7, 0.75], pose: [8.22, 6.25, 0]}
  - {name: shelf_r1, type: shelf, size: [0.9, 0.35, 1.5], pose: [10.12, 2.2, 0], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: shelf_r2, type: shelf, size: [0.9, 0.35, 1.5], pose: [10.12, 3.55, 0], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: shelf_r3, type: shelf, size: [0.9, 0.35, 1.5], pose: [10.12, 4.9, 0], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: shelf_r4, type: shelf, size: [0.9, 0.35, 1.5], pose: [10.12, 6.25, 0], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: counter_l, type: counter, size: [2.4, 0.6, 0.9], pose: [0.36, 5.5, 90]}
  - {name: table_l, type: table, size: [1.2, 0.7, 0.75], pose: [1.91, 5.5, 90]}
  - {name: shelf_l, type: shelf, size: [0.9, 0.35, 1.5], pose: [3.3, 6.2, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: cabinet_1, type: counter, size: [1.6, 0.5, 0.9], pose: [6, 7.62, 0]}
  - {name: cabinet_2, type: counter, size: [1.6, 0.5, 0.9], pose: [8.22, 7.62, 0]}
  - {name: table_m, type: table, size: [1.2, 0.7, 0.75], pose: [2, 8.3, 0]}
  - {name: shelf_m, type: shelf, size: [0.9, 0.35, 1.5], pose: [10.6, 8.7, 0], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: counter_top, type: counter, size: [3, 0.6, 0.9], pose: [6, 13.64, 0]}
  - {name: table_t1, type: table, size: [1.2, 0.7, 0.75], pose: [1.6, 11.7, 0]}
  - {name: table_t2, type: table, size: [1.2, 0.7, 0.75], pose: [10, 11.8, 0]}
  - {name: table_t3, type: table, size: [1.6, 0.8, 0.75], pose: [6, 11.3, 0]}
  - {name: shelf_t1, type: shelf, size: [0.9, 0.35, 1.5], pose: [3.8, 11.3, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: shelf_t2, type: shelf, size: [0.9, 0.35, 1.5], pose: [8.22, 11.3, 90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: shelf_t, type: shelf, size: [0.9, 0.35, 1.5], pose: [11.77, 13, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: side_table, type: table, size: [0.7, 0.7, 0.75], pose: [2.2, 1.2, 0]}
  - {name: shelf_low, type: shelf, size: [0.9, 0.35, 1.5], pose: [11.77, 1.5, -90], levels: [0.05, 0.45, 0.85, 1.25]}
  - {name: chair_1, type: chair, size: [0.45, 0.45, 0.9], pose: [2.55, 5.1, 90]}
  - {name: chair_2, type: chair, size: [0.45, 0.45, 0.9], pose: [2.55, 5.9, 90]}
  - {name: chair_3, type: chair, size: [0.45, 0.45, 0.9], pose: [1.3, 11.05, 0]}
  - {name: chair_4, type: chair, size: [0.45, 0.45, 0.9], pose: [2, 11.05, 0]}
  - {name: chair_5, type: chair, size: [0.45, 0.45, 0.9], pose: [10, 11.15, 0]}
  - {name: chair_6, type: chair, size: [0.45, 0.45, 0.9], pose: [2.2, 1.85, 180]}
  - {name: chair_7, type: chair, size: [0.45, 0.45, 0.9], pose: [5.5, 10.6, 0]}
  - {name: chair_8, type: chair, size: [0.45, 0.45, 0.9], pose: [6.5, 10.6, 0]}
  - {name: chair_9, type: chair, size: [0.45, 0.45, 0.9], pose: [2, 7.7, 0]}

containers:
  - {name: green bowl, type: bowl, size: [0.18, 0.07], colour: [40, 160, 50], on: bench_3b, at: [8.45, 5.05]}
  - {name: red bowl, type: bowl, size: [0.18, 0.07], colour: [200, 30, 30], on: bench_1b, at: [7.82, 2]}
  - {name: blue bowl, type: bowl, size: [0.18, 0.07], colour: [40, 70, 200], on: bench_1b, at: [8.12, 2.05]}
  - {name: basket, type: basket, size: [0.36, 0.26, 0.14], colour: [150, 110, 60], on: floor, at: [4.6, 12.9]}

objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: bench_2b, at: [8.62, 3.75]}
  - {name: tangerine, shape: ellipsoid, size: [0.062, 0.062, 0.052], colour: tangerine, on: bench_2b, at: [8.42, 3.7]}
  - {name: mandarin orange, shape: sphere, size: [0.07], colour: tangerine, on: bench_2b, at: [8.8, 3.5]}
  - {name: apple, shape: sphere, size: [0.075], colour: [170, 25, 35], on: bench_1a, at: [6.5, 2.4]}
  - {name: red pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: red, on: bench_3b, at: [7.92, 5.1]}
  - {name: green pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: [30, 130, 40], on: bench_3b, at: [8.22, 5.1]}
  - {name: yellow pepper, shape: ellipsoid, size: [0.075, 0.075, 0.095], colour: yellow, on: bench_3b, at: [8.07, 5.1]}
  - {name: hot dog, shape: ellipsoid, size: [0.16, 0.045, 0.045], colour: [205, 125, 70], on: bench_2a, at: [5.8, 3.35], yaw: 90}
  - {name: hamburger, shape: cylinder, size: [0.08, 0.055], colour: [175, 105, 50], on: bench_2a, at: [6, 3.35]}
  - {name: blue mug, shape: cylinder, size: [0.08, 0.095], colour: blue, on: table_l, at: [2.11, 5.7]}
  - {name: white mug, shape: cylinder, size: [0.08, 0.095], colour: white, on: counter_top, at: [5.45, 13.49]}
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: [225, 215, 195], on: counter_top, at: [5.2, 13.49]}
  - {name: soda can, shape: cylinder, size: [0.066, 0.122], colour: [200, 20, 25], on: cabinet_1, at: [6.2, 7.5], specular: true}
  - {name: bottle, shape: cylinder, size: [0.065, 0.22], colour: [60, 140, 200], on: counter_top, at: [6.5, 13.49], specular: true}
  - {name: lemon, shape: ellipsoid, size: [0.068, 0.055, 0.055], colour: [240, 225, 60], on: side_table, at: [2.35, 1.3]}
  - {name: banana, shape: ellipsoid, size: [0.18, 0.04, 0.035], colour: [230, 210, 60], on: shelf_r1, at: [10.22, 2.15], level: 2}
  - {name: toy car, shape: box, size: [0.1, 0.05, 0.04], colour: [30, 90, 200], on: shelf_t, at: [11.72, 13], level: 2}
  - {name: sponge, shape: box, size: [0.09, 0.06, 0.03], colour: [200, 220, 60], on: cabinet_2, at: [7.92, 7.52]}
  - {name: cereal box, shape: box, size: [0.19, 0.07, 0.28], colour: [220, 180, 40], on: shelf_r3, at: [10.32, 4.85], level: 2}
  - {name: tennis ball, shape: sphere, size: [0.067], colour: [200, 230, 50], on: table_t1, at: [1.9, 11.5]}

# The human moves the target once, a few seconds after the robot first sees it, to a free table or
# counter top out of the robot's view.
human: {target: orange, mode: after_seen, count: 1, delay_s: 3.0}
