name: line-3r
description: >-
  Straight from the home tool point (2, 1) of designs/planar-3r.yaml to (0.5, 2.0),
  rest to rest with a quintic timing law, in 1 s.
start: home
segments:
  - { type: line, to: [0.5, 2.0] }
timing: { law: quintic, duration: 1.0 }
