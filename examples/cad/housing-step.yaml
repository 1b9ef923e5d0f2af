# A scene read from a CAD tool's STEP export (docs/cad.md): the maintenance example's housing
# (examples/maintenance/housing-male-p50-auto.yaml) as one STEP AP214 assembly in mm,
# housing.step (written by tools/gen_cad_example.cpp with Open CASCADE): the housing with its
# 20 x 20 cm access opening, the bracket behind the opening and the stand, three parts that
# become three obstacles named as in the file. The P50 man reaches the part inside through
# the opening with his right arm; SOO with the automatic RRT-Connect escape reaches it.
name: housing-step
description: "The housing read from a STEP assembly through Open CASCADE."
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50}
# the part: behind the bracket, 17 cm inside the front wall, below the opening's middle
target: [46, -20, 109]
tolerance: 1.5
obstacles:
  # every part of the file, in the file's own unit (mm, read from the file), tessellated to
  # 0.5 mm; the file's origin is the scene's
  - {type: mesh, file: housing.step, deflection: 0.5 mm}
planner: {algorithm: soo-auto, step: 3, active: [right_arm], self_collision: true, resolution: 0.5}
evaluation:
  visibility: {component: bracket}
