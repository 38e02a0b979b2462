# Heat conduction accuracy against cost: a decaying cosine mode in an insulated unit square,
#   theta = 300 K + 100 K cos(pi x) cos(pi y) exp(-2 pi^2 kappa t / (rho c)),
# run to the time where the mode has decayed by exp(-0.5); the error is the relative L2 particle
# error of theta - 300 K against the analytic mode (computed from the last HDF5 frame).
#   scripts/study.py run scripts/studies/heat.yaml [--ranks N] [--out DIR]
name: heat
kind: heat_mode
description: >
  A decaying cosine mode (heat only, insulated unit square, rho = c = kappa = 1, amplitude 100 K
  on 300 K) run until it has decayed by exp(-0.5). Error: relative L2 over particles of
  theta - 300 K against the analytic solution. Sweeps: cell size with the three kernels; number
  of time steps with the three integrators; particles per cell; FLIP against PIC; KSP tolerance
  and preconditioner (PETSc options on the command line). Unless a sweep says otherwise: dx = 1/64,
  quadratic kernel, 2x2 particles per cell, BDF2, 64 steps, FLIP, CG + Jacobi with rtol 1e-10.
  The time sweep uses the linear kernel, whose space error at dx = 1/64 is the smallest, so that
  the time error shows.
cost: step   # Pareto and guidance on stepping time: start-up (~0.6 s) dominates the process time here
analysis: {T0: 300.0, amplitude: 100.0, decay: 0.5, length: 1.0}
base:
  dimension: 2
  domain: {lower: [-0.25, -0.25], upper: [1.25, 1.25], dx: 0.015625}
  kernel: quadratic
  time: {end: 1.0}
  effects: [heat]
  materials:
    - {name: slab, model: fixed_corotated, density: 1.0, youngs_modulus: 1.0, poisson_ratio: 0.3,
       specific_heat: 1.0, conductivity: 1.0}
  bodies: []
  heat: {integrator: bdf2, transfer: flip}
defaults: {domain.dx: 0.015625, kernel: quadratic, ppc: 2, steps: 64, heat.integrator: bdf2, heat.transfer: flip}
sweeps:
  - name: space (dx x kernel)
    product: {domain.dx: [0.0625, 0.03125, 0.015625, 0.0078125], kernel: [linear, quadratic, cubic]}
  - name: time (steps x integrator)
    set: {kernel: linear}
    product: {steps: [4, 8, 16, 32, 64, 128, 256], heat.integrator: [backward_euler, bdf2, crank_nicolson]}
  - name: particles per cell
    product: {ppc: [1, 2, 3, 4]}
  - name: PIC vs FLIP
    product: {heat.transfer: [pic, flip], domain.dx: [0.03125, 0.015625]}
  - name: KSP rtol x PC
    product:
      petsc: ["-heat_ksp_rtol 1e-2", "-heat_ksp_rtol 1e-4", "-heat_ksp_rtol 1e-6",
              "-heat_ksp_rtol 1e-2 -heat_pc_type gamg", "-heat_ksp_rtol 1e-4 -heat_pc_type gamg",
              "-heat_ksp_rtol 1e-6 -heat_pc_type gamg", "-heat_ksp_rtol 1e-10 -heat_pc_type gamg"]
guidance: >
  Reading the heat results. (1) The space error dominates from about 16 steps on: at dx = 1/64
  BDF2 and Crank-Nicolson reach the space floor (~9e-4, linear kernel) with 16-32 steps; backward
  Euler needs more than 256 steps to get there. (2) Crank-Nicolson with 4-8 steps shows errors
  *below* that floor: its time error has the opposite sign to the space error and they cancel at
  this one time; do not rely on it (it is not L-stable: see the stability suite's
  HeatContrast1e6HugeTimeStep, where it overshoots by 120 K at 1e6 explicit limits). Prefer BDF2
  with 16-32 steps per decay time. (3) The linear kernel is the most accurate and cheapest for
  pure conduction (0.95, 1.38 and 1.84e-3 at dx = 1/64 for linear, quadratic, cubic at 2x2
  particles per cell); its error falls ~4x per halving of dx. (4) More particles per cell do not
  reduce the error (the grid sets it). (5) PIC transfer over-diffuses: about 50x the FLIP error.
  (6) The KSP tolerance must be 1e-6 or tighter: rtol 1e-2 gives an error of 0.65, 1e-4 gives
  0.04 (Jacobi) or 0.008 (GAMG); rtol 1e-6 and 1e-10 give the same error at nearly the same cost.
  Process time is dominated by start-up (~0.6 s) below ~50k particles here; the stepping-time
  panel shows the cost of the work itself.
guidance_exclude:
  - {match: {heat.integrator: crank_nicolson, steps: 4}, reason: "time and space errors cancel"}
  - {match: {heat.integrator: crank_nicolson, steps: 8}, reason: "time and space errors cancel"}
