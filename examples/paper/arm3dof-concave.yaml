# The design paper's Figs 14 and 15: the 3-DOF arm (upper arm 40 cm, forearm 30 cm) and a
# concave obstacle made of two triangles (a V whose opening faces the hand). With the default
# step (0.1 rad) the hand walks into the concavity and is locked there, repeating postures;
# with step 0.06 rad it slides out past the edge and reaches the target.
#   manikin plan examples/paper/arm3dof-concave.yaml              -> stalled (Fig 14)
#   manikin plan examples/paper/arm3dof-concave.yaml --step 0.06  -> reached (Fig 15)
name: arm3dof-concave
description: 3-DOF arm 40/30 cm, a V of two triangles; step 0.1 rad is locked inside, 0.06 rad escapes
units: {length: cm, angle: deg}
robot: {preset: arm3dof, links: [40, 30], radius: 2.5}
start: [25, 20, 105]
target: [50, -18, 28]
tolerance: 2
obstacles:
  - {type: triangle, name: wing_left, vertices: [[35, -5, 40], [32, -3, 27], [18, -2, 37]], thickness: 1}
  - {type: triangle, name: wing_right, vertices: [[35, -5, 40], [32, -3, 27], [29, 10, 37]], thickness: 1}
planner: {algorithm: soo, objective: distance, step: 0.1 rad, resolution: 0.2}
