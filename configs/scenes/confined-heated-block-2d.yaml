# A block that fills its box (slip walls on all sides) is heated through its walls (400 K, the
# block starts at 300 K) and pushes on them: thermal expansion F = F_E F_theta, so the block
# carries a compressive stress -d K beta (theta - theta_ref) where it has warmed (about -2 K beta
# dtheta = -21 kPa when uniform at 400 K; K = lambda + mu in 2D plane strain). Conductivity
# exaggerated so the heat reaches the centre within the run.
#   build/apps/caldera run configs/scenes/confined-heated-block-2d.yaml
dimension: 2
domain: {lower: [0, 0], upper: [0.4, 0.4], dx: 0.02}
kernel: quadratic
time: {end: 1.0, frames: 20, cfl: 0.4, dt_max: 1.0e-3}
effects: [mechanics, heat, thermal_expansion]
materials:
  - name: block
    model: fixed_corotated
    density: 1000
    youngs_modulus: 1.0e6
    poisson_ratio: 0.3
    specific_heat: 1000
    conductivity: 4.0e4
    expansion_coefficient: 1.0e-4
    reference_temperature: 300
bodies:
  # [2 dx, L - 2 dx]: the wall planes (node rows 0-2 of each side hold the walls), so the block meets them.
  - {shape: box, lower: [0.04, 0.04], upper: [0.36, 0.36], material: block, particles_per_cell: 4, temperature: 300}
boundaries:
  default: {type: slip, temperature: 400}
output: {directory: output/confined-heated-block-2d}
