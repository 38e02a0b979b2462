# A soft elastic block dropped onto the floor: the foundation's mechanics check.
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.01}
kernel: quadratic
time: {end: 0.5, frames: 10, cfl: 0.4, dt_max: 1.0e-3}
effects: [mechanics, gravity]
materials:
  - {name: jelly, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e5, poisson_ratio: 0.3}
bodies:
  - {shape: box, lower: [0.3, 0.4], upper: [0.6, 0.7], material: jelly, particles_per_cell: 4}
boundaries:
  default: {type: separating, friction: 0.2}
output: {directory: output/elastic-drop-2d}
