# A fast sand slide: a block of sand thrown along a rough floor at 6 m/s shears against it and
# stops; the elastic energy each return mapping removes becomes heat (plastic heating, Taylor-
# Quinney 0.9), so the sand warms where it shears: along the floor and in the pile's toe. The
# specific heat is exaggerated down (c = 2 J/(kg K)) so that the warming is kelvins, not millikelvins.
#   build/apps/caldera run configs/scenes/sand-slide-heating-2d.yaml
dimension: 2
domain: {lower: [0, 0], upper: [1.2, 0.3], dx: 0.01}
kernel: quadratic
time: {end: 0.5, frames: 20, cfl: 0.5, dt_max: 2.0e-4}
effects: [mechanics, gravity, plasticity, heat, plastic_heating]
materials:
  - name: sand
    model: unilateral_quartic
    density: 1600
    youngs_modulus: 1.0e6
    poisson_ratio: 0.3
    friction_angle_deg: 33
    specific_heat: 2
    conductivity: 0.01
    taylor_quinney: 0.9
bodies:
  - {shape: box, lower: [0.05, 0.02], upper: [0.25, 0.12], material: sand, particles_per_cell: 4, velocity: [6, 0], temperature: 300}
boundaries:
  default: {type: separating, friction: 0.6}
output: {directory: output/sand-slide-heating-2d}
