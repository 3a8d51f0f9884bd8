name: planar-wall
description: >-
  Link lengths and joint layout of a planar arm that must reach behind a wall: the
  planar-3r base with each link between 0.6 and 1.4 m, an optional fourth joint, and the
  third joint revolute or prismatic; reach (links plus any prismatic stroke) at most
  3.6 m.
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
constraints: { reach: { max: 3.6 } }
sampler: { type: sobol, count: 256, seed: 7 }
evaluation: { resolution: 25, tolerance: 2% }
pareto:
  - { figure: reach_behind_depth, obstacle: wall, sense: max }
  - { figure: w_free, sense: max }
  - { figure: excluded, sense: min }
pareto_search: { population: 48, evaluations: 768, seed: 1 }
sensitivity: { enabled: false }
