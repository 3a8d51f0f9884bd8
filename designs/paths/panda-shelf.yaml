name: panda-shelf
description: >-
  The Panda-like arm (designs/panda-like-7r.yaml) carries its tool, held pointing down,
  from home along the front of the shelf (obstacles/shelf.yaml), close to its boards,
  from one side to the other and back: a polyline at the start orientation, rest to
  rest (trapezoidal timing) in 4 s.
start: home
segments:
  - type: polyline
    points:
      - [0.30, -0.30, 0.45]
      - [0.33, 0.00, 0.40]
      - [0.30, 0.30, 0.45]
      - [0.307, 0.0, 0.487]
timing: { law: trapezoidal, duration: 4.0, ramp: 0.2 }
