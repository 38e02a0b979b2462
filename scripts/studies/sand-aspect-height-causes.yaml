# Where the tall 2D columns' deposits lose their height (issue: deposits that keep their height): the
# a = 4 and a = 8 columns of sand-aspect, and a = 4 with one candidate cause changed at a time.
#   scripts/study.py run scripts/studies/sand-aspect-height-causes.yaml [--ranks N] [--out DIR]
name: sand-aspect-height-causes
kind: sand_collapse
description: >
  The validated 2D set-up of sand-aspect (StVK-Hencky with Drucker-Prager, plane-strain match,
  E = 10 MPa, phi = 30 deg, the volume correction, flip_blend 0.95, sticky floor, a slip back wall
  of friction 0.5, dx = 5 mm, 2x2 particles per cell, quadratic kernel, CFL 0.5) at a = 4 and 8, and
  the a = 4 column with one candidate changed: the back wall sticky or frictionless, 3x3 particles
  per cell (and 3x3 at the other aspect ratios), half the cell. Measured besides the deposit: the surface top when the front stopped
  and what it lost after (settling), and the packing (particles bunched below their volumes).
analysis:
  L0: 0.1
  H0: 0.2
  geometry: plane
  validation: true
base:
  dimension: 2
  domain: {lower: [0, 0], upper: [0.9, 0.25], dx: 0.005}
  kernel: quadratic
  time: {end: 1.2, frames: 24, cfl: 0.5, dt_max: 1.0e-3}
  flip_blend: 0.95
  effects: [mechanics, gravity, plasticity]
  materials:
    - {name: sand, model: stvk_hencky, density: 1600, youngs_modulus: 1.0e7, poisson_ratio: 0.3,
       alpha: 0.35355339059327373, volume_correction: true}
  bodies:
    - {shape: box, lower: [0.01, 0.01], upper: [0.11, 0.21], material: sand}
  boundaries:
    default: {type: sticky}
    x_lower: {type: slip, friction: 0.5}
defaults: {domain.dx: 0.005, ppc: 2, H0: 0.4, time.end: 1.3, domain.upper: [1.4, 0.45]}
sweeps:
  - name: the validated set-up
    cases:
      - {}
      - {H0: 0.8, time.end: 1.6, domain.upper: [2.0, 0.85]}
  - {name: sticky back wall, cases: [{boundaries.x_lower.type: sticky, boundaries.x_lower.friction: null}]}
  - {name: frictionless back wall, cases: [{boundaries.x_lower.friction: 0.0}]}
  - {name: 3x3 particles per cell, cases: [{ppc: 3}]}
  - {name: half the cell (dx 2.5 mm), cases: [{domain.dx: 0.0025}]}
  # The candidate that raised the a = 4 deposit, across the rest of sand-aspect's table (a = 4 is the row above).
  - name: 3x3 particles per cell, the other aspect ratios
    cases:
      - {ppc: 3, H0: 0.05, time.end: 0.8, domain.upper: [0.4, 0.1]}
      - {ppc: 3, H0: 0.1, time.end: 1.0, domain.upper: [0.6, 0.15]}
      - {ppc: 3, H0: 0.2, time.end: 1.2, domain.upper: [0.9, 0.25]}
      - {ppc: 3, H0: 0.8, time.end: 1.6, domain.upper: [2.0, 0.85]}
