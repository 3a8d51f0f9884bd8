name: panda-shelf
description: >-
  The Panda-like arm (designs/panda-like-7r.yaml) carries its tool, held pointing down,
  from home along the front of the shelf (obstacles/shelf.yaml), close to its boards,
  from one side to the other and back home: a C2 spline at the start orientation, rest
  to rest (quintic timing) in 4 s. Smooth, so that acceleration-level methods (plan,
  torque) can follow it as well as the velocity-level ones (track).
start: home
segments:
  - type: spline
    points:
      - [0.30, -0.30, 0.45]
      - [0.33, 0.00, 0.40]
      - [0.30, 0.30, 0.45]
      - [0.307, 0.0, 0.487]
timing: { law: quintic, duration: 4.0 }
