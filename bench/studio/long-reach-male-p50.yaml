# The studio benchmark's long run (bench/bench_studio.cpp, tests/browser/): a standing P50 man
# reaches for a point low in front of his right hand, beside a table, with a tiny step (0.0015
# deg: no one would plan so, but SOO then iterates for about a second before it reaches): long
# enough to count the snapshots the pages receive and to compare the planner's time with and
# without the studio watching.
name: long-reach-male-p50
description: "A long SOO run for the studio benchmark: small step, far target, whole body."
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50}
target: [55, -25, 85]
tolerance: 1
obstacles:
  - {type: box, name: table, center: [60, 30, 36], size: [50, 90, 72]}
planner: {algorithm: soo, step: 0.0015, active: [right_arm, torso], max_iterations: 60000}
