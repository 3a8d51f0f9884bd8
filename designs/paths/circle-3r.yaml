name: circle-3r
description: >-
  One counter-clockwise turn of the circle about (1.5, 1.0) through the home tool point
  (2, 1) of designs/planar-3r.yaml, at constant speed in 1 s.
start: home
segments:
  - { type: circle, centre: [1.5, 1.0], turns: 1 }
timing: { law: constant_speed, duration: 1.0 }
cycles: 1
