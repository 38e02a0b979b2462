# A frozen sand column on a hot plate (phase change + temperature tables). Below 273 K the sand
# is frozen: friction 45 degrees and stiff, so the column stands. The floor is held at 400 K; heat
# conducts up (conductivity exaggerated so that it happens within the run), each particle's
# latent-heat buffer fills at 273 K, and the melted sand (friction 8 degrees, mu and lambda x 0.05)
# slumps from the bottom up. docs/couplings.md describes the couplings.
#   build/apps/caldera run configs/scenes/frozen-sand-slump-2d.yaml
dimension: 2
domain: {lower: [0, 0], upper: [0.6, 0.25], dx: 0.01}
kernel: quadratic
time: {end: 1.0, frames: 20, cfl: 0.5, dt_max: 2.0e-4}
effects: [mechanics, gravity, plasticity, heat, phase_change]
materials:
  - name: frozen_sand
    model: unilateral_quartic
    density: 1600
    youngs_modulus: 1.0e6
    poisson_ratio: 0.3
    friction_angle_deg: 45
    specific_heat: 800
    conductivity: 3.0e4        # exaggerated: the thaw front climbs the column in about a second
    melting_temperature: 273
    latent_heat: 2.0e4         # J/kg, small so that the melt keeps pace with the conduction
    melted_mu_factor: 0.05
    tables: {friction_angle_deg: {temperature: [272, 274], value: [45, 8]}}
bodies:
  - {shape: box, lower: [0.25, 0.02], upper: [0.35, 0.17], material: frozen_sand, particles_per_cell: 4, temperature: 260}
boundaries:
  default: {type: separating, friction: 0.5}
  y_lower: {type: sticky, temperature: 400}
output: {directory: output/frozen-sand-slump-2d}
