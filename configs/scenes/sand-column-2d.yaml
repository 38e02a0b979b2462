# Granular column collapse (quasi-2D, plane strain), aspect ratio a = H0/L0 = 2: a column of sand
# released against the left wall spreads along the floor. Compare the run-out (L_inf - L0)/L0 with
# Lube et al. 2005 (about 1.9 a^(2/3) for a > 1.8); see docs/accuracy.md.
dimension: 2
domain: {lower: [0, 0], upper: [1.0, 0.4], dx: 0.005}
kernel: quadratic
time: {end: 0.8, frames: 40, cfl: 0.5, dt_max: 2.0e-4}
effects: [mechanics, gravity, plasticity]
materials:
  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 5.0e6, poisson_ratio: 0.3,
     friction_angle_deg: 30}
bodies:
  - {shape: box, lower: [0.01, 0.01], upper: [0.11, 0.21], material: sand, particles_per_cell: 4}
boundaries:
  default: {type: separating, friction: 0.5}
  x_lower: {type: slip}
output: {directory: output/sand-column-2d}
