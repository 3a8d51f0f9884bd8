name: circle-3r-cw
description: >-
  The circle of circle-3r.yaml the other way round: one clockwise turn about (1.5, 1.0)
  through (2, 1), at constant speed in 1 s.
start: home
segments:
  - { type: circle, centre: [1.5, 1.0], turns: -1 }
timing: { law: constant_speed, duration: 1.0 }
cycles: 1
