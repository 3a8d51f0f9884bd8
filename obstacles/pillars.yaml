name: pillars
description: >-
  Mixed planar shapes around a planar arm of reach 3 m: a round pillar, a hexagonal
  column and a capsule-shaped rail, each with a 2 cm clearance margin.
planar:
  - name: pillar
    shape: { type: circle, radius: 0.3 }
    pose: { xy: [0.0, 1.8] }
    margin: 0.02
  - name: column
    shape: { type: polygon, points: [[0.3, 0.0], [0.15, 0.26], [-0.15, 0.26], [-0.3, 0.0], [-0.15, -0.26], [0.15, -0.26]] }
    pose: { xy: [-1.7, -0.6], angle_deg: 15 }
    margin: 0.02
  - name: rail
    shape: { type: capsule, length: 1.2, radius: 0.08 }
    pose: { xy: [1.4, -1.4], angle_deg: 45 }
    margin: 0.02
