# The default scene: a hot column of sand collapses onto a cold floor. The sand flows
# (unilateral quartic Hencky + Drucker-Prager) while heat conducts out of it into the floor
# (implicit conduction on the particles, solved with PETSc CG).
dimension: 2
domain: {lower: [0, 0], upper: [1, 0.5], dx: 0.01}
kernel: quadratic
time: {end: 0.5, frames: 25, cfl: 0.5, dt_max: 2.0e-4}
effects: [mechanics, gravity, plasticity, heat]
materials:
  - name: sand
    model: unilateral_quartic
    density: 1600
    youngs_modulus: 1.0e6
    poisson_ratio: 0.3
    friction_angle_deg: 33
    specific_heat: 800
    conductivity: 400     # exaggerated so that the cooling shows within the collapse
bodies:
  - {shape: box, lower: [0.05, 0.02], upper: [0.25, 0.32], material: sand, particles_per_cell: 4, temperature: 600}
boundaries:
  default: {type: separating, friction: 0.5}
  y_lower: {type: sticky, temperature: 300}
# A PIC/FLIP blend: pure FLIP lets the quadratic kernel's small undershoots at the cold floor
# accumulate on moving particles; pure PIC smears the hot core within a few hundred steps.
heat: {transfer: blend, flip_blend: 0.9}
output: {directory: output/default}
