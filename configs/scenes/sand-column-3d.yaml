# A 3D granular column (square base, a = H0/L0 = 2) collapsing onto a rough floor.
dimension: 3
domain: {lower: [0, 0, 0], upper: [0.6, 0.3, 0.6], dx: 0.01}
kernel: quadratic
time: {end: 0.6, frames: 30, cfl: 0.5, dt_max: 2.0e-4}
effects: [mechanics, gravity, plasticity]
materials:
  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 5.0e6, poisson_ratio: 0.3,
     friction_angle_deg: 30}
bodies:
  - {shape: box, lower: [0.25, 0.02, 0.25], upper: [0.35, 0.22, 0.35], material: sand, particles_per_cell: 8}
boundaries:
  default: {type: separating, friction: 0.5}
output: {directory: output/sand-column-3d}
