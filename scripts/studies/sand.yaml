# Granular column collapse (2D, plane strain) accuracy against cost.
#   scripts/study.py run scripts/studies/sand.yaml [--ranks N] [--out DIR]
name: sand
kind: sand_collapse
description: >
  A sand column L0 = 0.1 m wide and H0 = 0.2 m high (a = H0/L0 = 2) stands against a slip left
  wall on a rough floor (Coulomb 0.5) and collapses under gravity for 0.8 s. Unilateral quartic
  Hencky energy with Drucker-Prager plasticity, E = 1 MPa, nu = 0.3, friction angle 30 deg,
  rho = 1600 kg/m^3. Measured at the end: run-out (L_inf - L0)/L0, final height H_inf/L0 (front and
  top at the 99.5th percentile of particle x and y plus half a particle spacing), total mass at the
  end against the start. Compared with Lube et al. 2005 for quasi-2D collapses:
  (L_inf - L0)/L0 = 1.2 a for a < 1.8, 1.9 a^(2/3) beyond (3.02 here). The error on the Pareto
  front is the run-out's relative deviation from the finest case (dx = 2.5 mm, 2x2 particles per
  cell), not from the experiment. Sweeps: dx x particles per cell, kernel order, CFL number and
  energy model, each from dx = 10 mm, 2x2 particles per cell, quadratic kernel, CFL 0.5,
  unilateral_quartic.
analysis:
  L0: 0.1
  H0: 0.2
  wall_cells: 2
  reference: {domain.dx: 0.0025, ppc: 2}
base:
  dimension: 2
  domain: {lower: [0, 0], upper: [0.8, 0.32], dx: 0.01}
  kernel: quadratic
  time: {end: 0.8, frames: 2, cfl: 0.5, dt_max: 1.0e-3}
  effects: [mechanics, gravity, plasticity]
  materials:
    - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3,
       friction_angle_deg: 30}
  bodies:
    - {shape: box, lower: [0.02, 0.02], upper: [0.12, 0.22], material: sand}
  boundaries:
    default: {type: separating, friction: 0.5}
    x_lower: {type: slip}
defaults: {domain.dx: 0.01, ppc: 2, kernel: quadratic, time.cfl: 0.5, materials.0.model: unilateral_quartic}
sweeps:
  - name: resolution (dx x ppc)
    product: {domain.dx: [0.02, 0.01, 0.005], ppc: [2, 3]}
    cases: [{domain.dx: 0.0025, ppc: 2}]
  - name: kernel
    product: {kernel: [linear, quadratic, cubic]}
  - name: CFL
    product: {time.cfl: [0.25, 0.5, 0.9]}
  - name: energy model
    product: {materials.0.model: [unilateral_quartic, stvk_hencky, quartic]}
guidance: >
  The run-out is a model result as much as a numerical one: the friction angle and the floor's
  friction set it, and Lube's law has a scatter of roughly 10-20 % between experiments. Use the
  self-convergence column to choose a resolution, and the Lube column to judge the model.
