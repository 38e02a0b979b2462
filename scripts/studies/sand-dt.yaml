# Why the a = 2 column's run-out depends on the time step (issue 12): CFL 0.9 .. 0.05 at 10 mm
# for the floor (Coulomb 0.5, frictionless, sticky), the wall layer, the kernel, the particles per
# cell and the resolution. docs/sand.md, "Validation", "The time step".
#   scripts/study.py run scripts/studies/sand-dt.yaml [--ranks N] [--out DIR]
name: sand-dt
kind: sand_collapse
description: 'The a = 2 column of sand-setup (L0 = 0.1 m, H0 = 0.2 m, StVK-Hencky E = 10 MPa,
  plane-strain match of phi = 30 deg, slip back wall with the default''s Coulomb 0.5, floor
  Coulomb 0.5, dx = 10 mm, 2x2 particles per cell, quadratic kernel) at CFL 0.9, 0.45, 0.2, 0.1,
  0.05 (0.025 for the baseline; the time step scales with it: 8.2e-5 s at 0.9), one change at a
  time: a frictionless floor (the flow reaches the domain end, so these cases stop at 0.4 s and
  their run-out is the front at 0.4 s), a sticky floor, a one-row wall layer (boundaries.cells 1),
  the cubic kernel, 3x3 particles per cell, dx = 5 mm. The transfer (APIC here, and flip_blend 0.95
  and 0.99 in one sweep; PIC was measured with a local patch) is what carries the time-step dependence:
  docs/sand.md.'
analysis:
  L0: 0.1
  H0: 0.2
  geometry: plane
  reference:  # the baseline at the smallest step (time.end null: not the frictionless floor's 0.4 s case)
    time.cfl: 0.05
    time.end: null
base:
  dimension: 2
  domain:
    lower:
    - 0
    - 0
    upper:
    - 0.9
    - 0.3
    dx: 0.01
  kernel: quadratic
  time:
    end: 1.2
    frames: 24
    cfl: 0.5
    dt_max: 0.001
  effects:
  - mechanics
  - gravity
  - plasticity
  materials:
  - name: sand
    model: stvk_hencky
    density: 1600
    youngs_modulus: 1.0e7
    poisson_ratio: 0.3
    alpha: 0.35355339059327373
  bodies:
  - shape: box
    lower:
    - 0.01
    - 0.01
    upper:
    - 0.11
    - 0.21
    material: sand
  boundaries:
    default:
      type: separating
      friction: 0.5
    x_lower:
      type: slip
defaults:
  domain.dx: 0.01
  ppc: 2
  H0: 0.2
sweeps:
- name: floor Coulomb 0.5
  product:
    time.cfl: [0.9, 0.45, 0.2, 0.1, 0.05, 0.025]
- name: frictionless floor (front at 0.4 s)
  set: {boundaries.default.friction: 0.0, time.end: 0.4, time.frames: 8}
  product:
    time.cfl: [0.9, 0.45, 0.2, 0.1, 0.05]
- name: sticky floor
  set: {boundaries.default.type: sticky}
  product:
    time.cfl: [0.9, 0.45, 0.2, 0.1]
- name: one-row wall layer
  set: {boundaries.cells: 1}
  product:
    time.cfl: [0.9, 0.45, 0.2, 0.1]
- name: cubic kernel
  set: {kernel: cubic}
  product:
    time.cfl: [0.9, 0.45, 0.2, 0.1]
- name: 3x3 particles per cell
  set: {ppc: 3}
  product:
    time.cfl: [0.9, 0.45, 0.2, 0.1]
- name: APIC with a FLIP part (flip_blend)
  product:
    flip_blend: [0.95, 0.99]
    time.cfl: [0.9, 0.2]
  cases:
  - {flip_blend: 0.99, time.cfl: 0.05}
  - {time.cfl: 0.9}
- name: dx = 5 mm
  set: {domain.dx: 0.005, domain.upper: [0.9, 0.25]}
  product:
    time.cfl: [0.9, 0.5, 0.2]
guidance: >
  Reading the time-step study (docs/sand.md, "Validation", "The time step"). The "vs reference"
  column is the change from the baseline at CFL 0.05, not an error: no case here is converged. The
  baseline's 99.5 % run-out falls 2.85, 2.55, 2.14, 1.79, 1.47, 1.28 from CFL 0.9 to 0.025: the
  last halving still takes 0.19, no plateau. A sticky floor (2.31 to 1.52), a one-row wall layer (3.48 to 2.07), the cubic kernel
  (2.56 to 1.52) and 3x3 particles per cell (2.93 to 1.79) fall as steeply: neither the floor's
  friction nor the wall layer carries the dependence. A frictionless floor (the front at 0.4 s:
  4.50 to 3.87) falls 3x less: the basal shear layer is where most is lost. The momentum transfer
  carries it: APIC loses the non-affine part of the velocity at every step (measured with a local
  patch: PIC 0.52 to 0.07); Caldera's flip_blend 0.99 gives 3.35, 3.28, 3.14 at CFL 0.9, 0.2, 0.05
  and 0.95 gives 3.31 to 3.13 from CFL 0.9 to 0.2. At 5 mm the same CFL range
  (0.9 to 0.2) costs 14 % of the run-out (3.71 to 3.20) against 25 % at 10 mm: the loss per unit
  time scales as dx^2/dt, so at a fixed CFL number it vanishes as the grid is refined.
