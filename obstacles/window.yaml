name: window
description: >-
  Two walls with a 0.6 m gap between them (a window) 1.5 m in front of a planar arm of
  reach 3 m; the arm must thread its links through the gap to reach beyond.
planar:
  - name: lower-wall
    shape: { type: box, size: [0.2, 2.0] }
    pose: { xy: [1.6, -1.3] }
  - name: upper-wall
    shape: { type: box, size: [0.2, 2.0] }
    pose: { xy: [1.6, 1.3] }
