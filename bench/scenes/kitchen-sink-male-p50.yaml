# Hard scene: the kitchen of the shared data (the meshes of KavrakiLab/motion_bench_maker's
# kitchen, BSD-3-Clause, in metres, z up; see examples/kitchen/) with the P50 man standing at
# the sink. He takes a glass standing in the basin (20 cm deep, its front rim 19 cm behind
# the counter's front edge) by its rim, 8 cm above the basin's bottom, under the wall
# cupboard that limits how far his head and trunk can lean in. His hand starts hanging below
# the counter's edge: the greedy walk drives it into the counter's front. Right arm and
# torso. Needs ../../../shared/data/scenes/ (skipped without it).
name: kitchen-sink-male-p50
description: "P50 man, standing, right arm + torso: a glass in the kitchen sink, under the wall cupboard"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50, position: [13, 28], facing: 0}
start: standing
target: [63, 10, 76]
tolerance: 1
obstacles:
  # the counter, 88 cm high, front at x = 35 cm; the basin x 54..99, y -14..49, bottom at 68 cm
  - {type: mesh, name: counter, file: ../../../shared/data/scenes/kitchen_counter.stl, units: m}
  - {type: mesh, name: dishwasher_door, file: ../../../shared/data/scenes/dishwasher_door.stl, units: m, position: [33.637, -72.851, 3.0766]}
  # the wall cupboard, 132 to 205 cm above the floor, front at x = 45 cm, its left door open
  - {type: mesh, name: cupboard, file: ../../../shared/data/scenes/cupboard.stl, units: m}
  - {type: mesh, name: cupboard_door, file: ../../../shared/data/scenes/cupboard_door_l.stl, units: m, position: [44.637, 54.793, 168.39], rotation: [0, 0, -90]}
planner: {algorithm: soo, step: 3, active: [right_arm, torso], self_collision: true, resolution: 0.5, escape: {time_limit: 2.0}}
