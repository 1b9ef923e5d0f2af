# Hard scene: the real shelves mesh of the shared data (../shared/data/scenes/shelves.stl, in
# metres: a unit 2 m wide, 1 m deep and 98 cm high, two compartments 31 and 55 cm high
# separated by a 6 cm shelf, a top board that overhangs 30 cm at the back), turned so that its
# open front faces the person, standing on a 55 cm plinth. The P95 man stands 36 cm in
# front of it and puts his right hand 25 cm deep into the upper compartment, just above the
# middle shelf (its front edge at 110 to 116 cm). His hand starts hanging below that edge:
# the greedy walk lifts it straight at the target and stops under the shelf's front edge.
# Right arm and torso. Needs ../../../shared/data/scenes/shelves.stl (skipped without it).
name: shelves-compartment-male-p95
description: "P95 man, standing, right arm + torso: 25 cm into the upper compartment of the shared shelves mesh"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P95}
start: standing
target: [61, -20, 126]
tolerance: 1
obstacles:
  # the mesh's floor is at z = -7.35 cm: lifted onto the plinth (55 cm) and turned half a turn
  # about the vertical, its front (the side without the overhang) at x = 36.2 cm
  - {type: mesh, name: shelves, file: ../../../shared/data/scenes/shelves.stl, units: m, position: [160, 0, 62.35], rotation: [0, 0, 180]}
  - {type: box, name: plinth, center: [86.4, 0, 27.5], size: [100.4, 200, 55]}
planner: {algorithm: soo, step: 3, active: [right_arm, torso], self_collision: true, resolution: 0.5, escape: {time_limit: 2.0}}
