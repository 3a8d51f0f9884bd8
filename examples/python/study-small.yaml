# A small design study for the Python quickstart: 16 Sobol samples of the planar 3R's
# first link length and third joint type against the wall, at a coarse accuracy.
name: quickstart
base: ../../designs/planar-3r.yaml
scenes: [../../obstacles/wall.yaml]
parameters:
  - { name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }
  - { name: l2, type: length, joint: 2, min: 0.6, max: 1.4 }
  - { name: t3, type: joint_type, joint: 3, choices: [revolute, prismatic] }
objective:
  - { figure: w_free, weight: 1.0 }
  - { figure: reach_behind_area, obstacle: wall, weight: 2.0 }
constraints: { total_length: { max: 3.4 } }
sampler: { type: sobol, count: 16, seed: 1 }
evaluation: { resolution: 17, tolerance: none }
