# A sand pile: a block of dry sand is dropped onto a rough floor, splashes and settles into a heap
# whose flanks stand at about the friction angle (unilateral quartic Hencky + Drucker-Prager).
# Used by the parallel tests (METIS rebalance, restart) and docs/scaling.md; run it on any rank count:
#   mpirun -n 2 caldera run configs/scenes/sand-pile-2d.yaml
dimension: 2
domain: {lower: [0, 0], upper: [1, 0.5], dx: 0.005}
kernel: quadratic
time: {end: 1.0, frames: 25, cfl: 0.5, dt_max: 2.0e-4}
effects: [mechanics, gravity, plasticity]
materials:
  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3, friction_angle_deg: 33}
bodies:
  - {shape: box, lower: [0.42, 0.12], upper: [0.58, 0.36], material: sand, particles_per_cell: 4, jitter: true}
boundaries:
  default: {type: separating, friction: 0.5}
  y_lower: {type: sticky}
parallel: {partitioner: metis, rebalance_threshold: 1.1}
output: {directory: output/sand-pile-2d, checkpoint_every_frames: 5}
