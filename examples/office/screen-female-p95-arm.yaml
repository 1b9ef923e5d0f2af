# Office design (the design paper's case, here standing): a desk with a mouse and a screen.
# Touch the far screen point: the P95 woman reaches it with the arm alone.
name: screen-female-p95-arm
description: "Touch the far screen point: the P95 woman reaches it with the arm alone."
units: {length: cm, angle: deg}
robot: {preset: manikin, member: female P95}
# Standing, elbows bent 20 deg (a straight arm is a singular start for the greedy walk).
start: [0, 0, 0, 0, 0, 0, 0, 0, 0, 20, 0, 0, 0, 0, 0, 0, 20, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
target: [60, 15, 135]
tolerance: 1
obstacles:
  - {type: box, name: desk, center: [60, 0, 47], size: [40, 120, 94]}
  - {type: box, name: screen, center: [75, 0, 135], size: [3, 60, 35]}
planner: {algorithm: soo, step: 3, active: [right_arm], self_collision: true, resolution: 0.5}
# The operator's refinement of the step on each stall (the lattice of 3 deg steps is coarse
# next to a 1 cm tolerance).
interventions:
  - {on_stall: 1, set_step: 1.5}
  - {on_stall: 2, set_step: 0.75}
  - {on_stall: 3, set_step: 0.4}
  - {on_stall: 4, set_step: 0.2}
