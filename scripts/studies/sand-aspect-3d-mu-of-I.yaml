# sand-aspect-3d with the mu(I) friction of the 2D sweep (Jop et al. 2006 glass beads) instead of the
# rate-independent cone, at a = 1.
#   scripts/study.py run scripts/studies/sand-aspect-3d-mu-of-I.yaml [--ranks N] [--out DIR]
name: sand-aspect-3d-mu-of-I
kind: sand_collapse
description: >
  The a = 1 case of sand-aspect-3d (a quarter of a cylinder R0 = H0 = 0.1 m in the corner of the
  frictionless symmetry planes x_lower and z_lower, floor Coulomb 0.5, StVK-Hencky E = 10 MPa,
  nu = 0.3, rho = 1600 kg/m^3, dx = 10 mm, 2x2x2 particles per cell, CFL 0.5) with mu(I):
  mu_s = 0.382, mu_2 = 0.643, I_0 = 0.279, d = 0.53 mm, rho_s = 2450 kg/m^3 (Jop, Forterre &
  Pouliquen 2006, glass beads; the 2D sweep's set). Against Lube et al. 2004.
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
  effects: [mechanics, gravity, plasticity]
  materials:
    - {name: sand, model: stvk_hencky, density: 1600, youngs_modulus: 1.0e7, poisson_ratio: 0.3,
       friction_law: mu_of_I, mu_s: 0.382, mu_2: 0.643, I_0: 0.279, grain_diameter: 5.3e-4, grain_density: 2450}
  bodies:
    - {shape: file, path: particles.csv, material: sand}
  boundaries:
    default: {type: separating, friction: 0.5}
    x_lower: {type: slip}
    z_lower: {type: slip}
defaults: {domain.dx: 0.01, ppc: 2, boundaries.x_lower.friction: 0.0, boundaries.z_lower.friction: 0.0}
sweeps:
  - name: mu(I), glass beads (Jop et al. 2006)
    cases:
      - {H0: 0.1, time.end: 0.5, domain.upper: [0.4, 0.15, 0.4]}
