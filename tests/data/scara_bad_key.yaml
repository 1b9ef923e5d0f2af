# 'stp' is a typo for 'step': the CLI must exit 2 with a located error and write nothing.
name: cli-scara-bad-key
units: {length: cm, angle: deg}
robot:
  preset: scara3r
  links: [20, 10, 20]
start: [0, 0, 0]
target: [30, 20, 0]
planner:
  algorithm: soo
  stp: 0.05 rad
