# Why the 3D collapse moves with the resolution (issue: 3D sand that converges): the a = 1 column of
# sand-aspect-3d at 10 cells across R0, one candidate changed at a time, and two at 20 cells (1.5 h).
#   scripts/study.py run scripts/studies/sand-aspect-3d-causes.yaml [--ranks N] [--out DIR]
name: sand-aspect-3d-causes
kind: sand_collapse
description: >
  The a = 1 quarter cylinder of sand-aspect-3d (R0 = H0 = 0.1 m, StVK-Hencky with Drucker-Prager,
  compression match, E = 10 MPa, phi = 30 deg, the volume correction, flip_blend 0.95, sticky floor,
  frictionless symmetry planes, 10 cells across R0, 2x2x2 particles per cell, quadratic kernel,
  CFL 0.5), and the same column with one candidate cause of the resolution dependence changed: the
  wall layer (one node row instead of the kernel's three), a Coulomb floor of friction 1 instead of
  the sticky one, 3x3x3 particles per cell, the cubic kernel, half the time step.
analysis:
  L0: 0.1
  H0: 0.1
  geometry: axisymmetric
  validation: true
base:
  dimension: 3
  domain: {lower: [0, 0, 0], upper: [0.4, 0.15, 0.4], dx: 0.01}
  kernel: quadratic
  time: {end: 0.8, frames: 16, cfl: 0.5, dt_max: 1.0e-3}
  flip_blend: 0.95
  effects: [mechanics, gravity, plasticity]
  materials:
    - {name: sand, model: stvk_hencky, density: 1600, youngs_modulus: 1.0e7, poisson_ratio: 0.3,
       friction_angle_deg: 30, volume_correction: true}
  bodies:
    - {shape: file, path: particles.csv, material: sand}
  boundaries:
    default: {type: sticky}
    x_lower: {type: slip}
    z_lower: {type: slip}
# The symmetry planes must be frictionless: a slip wall takes the default's friction unless told.
# Every case is the a = 1 column; each candidate is a sweep of its own (a row of the report).
defaults: {domain.dx: 0.01, ppc: 2, boundaries.x_lower.friction: 0.0, boundaries.z_lower.friction: 0.0,
           H0: 0.1, time.end: 0.5, domain.upper: [0.4, 0.15, 0.4]}
sweeps:
  - {name: the validated set-up, cases: [{}]}
  - {name: wall layer of one node row, cases: [{boundaries.cells: 1}]}
  - {name: Coulomb floor of friction 1, cases: [{boundaries.default.type: slip, boundaries.default.friction: 1.0}]}
  - {name: 3x3x3 particles per cell, cases: [{ppc: 3}]}
  - {name: cubic kernel, cases: [{kernel: cubic, domain.upper: [0.4, 0.17, 0.4]}]}  # its wall layer is a row thicker
  - {name: half the time step (CFL 0.25), cases: [{time.cfl: 0.25}]}
  - {name: 20 cells across R0, cases: [{domain.dx: 0.005}]}
  - {name: 20 cells across R0 and a wall layer of one node row, cases: [{domain.dx: 0.005, boundaries.cells: 1}]}
guidance: >
  docs/sand.md, "Why the 3D run-out moves with the cell". At 10 cells the particles, the kernel, the
  step and the floor's friction leave the fronts within a bin (film-free 0.60, 99.5 % 0.66-0.70);
  the static mass is 0.31 at 10 and 20 cells alike; the finer deposit has one more annulus of toe
  (its front stops about 7 mm thick, the coarse one's about a cell): a layer a cell thick is within
  a kernel radius of the sticky floor's nodes. A one-row wall layer slides instead (static 0.05,
  H_inf 0.63) and converges no better.
