name: near-singular-3r
description: >-
  A straight line from the home tool point (2, 1) of designs/planar-3r.yaml towards the
  base, its direction tuned so that the pseudo-inverse passes within about 1e-5 (sigma_min of the unit-free Jacobian) of a
  singularity (links 2 and 3 folded onto link 1): compare
  `redarm track ... --method pinv` with `--method nullspace --objectives
  manipulability=1 --nullspace-gain 5`, which keeps sigma_min above 0.06.
start: home
segments:
  - { type: line, to: [0.49336905311782403, 0.08116019606692498] }
timing: { law: quintic, duration: 1.0 }
