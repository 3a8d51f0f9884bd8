name: planar-front
description: >-
  The planar-wall design space (links 0.6 to 1.4 m, three or four joints, the third
  revolute or prismatic, reach at most 3.6 m) as a trade-off of three figures: reach
  behind the wall, collision-free workspace and the workspace the wall takes away.
  NSGA-II over every parameter after 256 Sobol samples: 1024 designs in all, a quarter of
  the 4096-design brute force that scripts/front-vs-brute.sh compares it with.
base: planar-3r.yaml
scenes: [../obstacles/wall.yaml]
parameters:
  - { name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }
  - { name: l2, type: length, joint: 2, min: 0.6, max: 1.4 }
  - { name: l3, type: length, joint: 3, min: 0.6, max: 1.4 }
  - { name: joints, type: joint_count, choices: [3, 4] }
  - { name: t3, type: joint_type, joint: 3, choices: [revolute, prismatic] }
objective:
  - { figure: w_free, weight: 1.0 }
  - { figure: reach_behind_area, obstacle: wall, weight: 4.0 }
  - { figure: singular_interior, weight: -10.0 }
pareto:
  - { figure: reach_behind_depth, obstacle: wall, sense: max }
  - { figure: w_free, sense: max }
  - { figure: excluded, sense: min }
constraints: { reach: { max: 3.6 } }
sampler: { type: sobol, count: 256, seed: 7 }
evaluation: { resolution: 25, tolerance: 2% }
pareto_search: { population: 48, evaluations: 768, seed: 1 }
sensitivity: { pareto_points: 8 }
