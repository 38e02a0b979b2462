# Explicit against implicit time integration on the a = 2 sand column (issue 20): what the
# semi-implicit step (backward Euler elasticity, plasticity after the solve) costs and where it
# departs from the explicit run as its step grows.
#   scripts/study.py run scripts/studies/sand-implicit.yaml [--ranks N] [--out DIR]
name: sand-implicit
kind: sand_collapse
description: >
  The a = 2 column of sand-aspect (L0 = 0.1 m, H0 = 0.2 m, dx = 5 mm, 2x2 particles per cell,
  quadratic kernel, flip_blend 0.95, sticky floor, slip back wall, volume correction) with the
  unilateral quartic (E = 10 MPa, nu = 0.3, plane-strain match of phi = 30 deg), the model the notes
  introduce for semi-implicit integration. Reference: the explicit run (its step follows the
  current wave speed). Implicit cases: time.dt_max 1e-3 down to 1.25e-4 s (cfl 0.5 of the motion
  also limits the step); Newton and Krylov counts per case.
analysis:
  L0: 0.1
  H0: 0.2
  geometry: plane
  reference: {time.integrator: explicit}
base:
  dimension: 2
  domain: {lower: [0, 0], upper: [0.9, 0.25], dx: 0.005}
  kernel: quadratic
  time: {end: 1.2, frames: 12, cfl: 0.5, dt_max: 1.0e-3}
  flip_blend: 0.95
  effects: [mechanics, gravity, plasticity]
  materials:
    - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e7, poisson_ratio: 0.3,
       alpha: 0.35355339059327373, volume_correction: true}
  bodies:
    - {shape: box, lower: [0.01, 0.01], upper: [0.11, 0.21], material: sand}
  boundaries:
    default: {type: sticky}
    x_lower: {type: slip, friction: 0.5}
defaults: {ppc: 2}
sweeps:
  - name: explicit
    cases:
      - {time.integrator: explicit}
  - name: implicit
    cases:
      - {time.integrator: implicit, time.dt_max: 1.0e-3}
      - {time.integrator: implicit, time.dt_max: 5.0e-4}
      - {time.integrator: implicit, time.dt_max: 2.5e-4}
      - {time.integrator: implicit, time.dt_max: 1.25e-4}
