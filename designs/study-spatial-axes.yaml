name: spatial-axes
description: >-
  Joint axis layouts of the spatial-4r arm among the shipped table: which of elbow and
  wrist should turn about y, about z or about x, with link radii from 2 to 5 cm.
base: spatial-4r.yaml
scenes: [../obstacles/table.yaml]
parameters:
  - { name: elbow_axis, type: axis, joint: 3, choices: ["y", "z", "x"] }
  - { name: wrist_axis, type: axis, joint: 4, choices: ["y", "z", "x"] }
  - { name: radius, type: radius, min: 0.02, max: 0.05 }
objective:
  - { figure: w_free, weight: 1.0 }
  - { figure: singular_interior, weight: -5.0 }
sampler: { type: grid, levels: 2 }
evaluation: { resolution: 13, tolerance: 5% }
