// Benchmark: what each thermo-mechanical effect costs. One 2D sand column (a slump under gravity,
// so that the return mapping projects) is run with one effect set after another; for each, the
// seconds per step and the share of every stage (from the Simulation's stage timers, warm-up
// excluded) are printed. The second row is the mechanics-only scene with heat enabled but a uniform
// conductivity (no contrast): the price of the heat solve alone.
//   build/apps/bench_effects [-n 100] [-steps 200]
#include "scene/scene.hpp"
#include "sim/simulation.hpp"

#include <petscsys.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

using namespace caldera;

namespace {

std::string scene(int n, const std::string& effects, bool tables) {
  std::ostringstream os;
  os << "dimension: 2\ndomain: {lower: [0, 0], upper: [1, 0.5], dx: " << 1.0 / n << "}\n"
     << "time: {end: 1, cfl: 0.4, dt_max: 2.0e-4}\n"
     << "effects: [" << effects << "]\nmaterials:\n"
     << "  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3,\n"
     << "     friction_angle_deg: 33, specific_heat: 800, conductivity: 1.0, expansion_coefficient: 1.0e-4,\n"
     << "     reference_temperature: 300, taylor_quinney: 0.9, melting_temperature: 350, latent_heat: 1.0e4"
     << (tables ? ",\n     tables: {friction_angle_deg: {temperature: [300, 400], value: [33, 20]}}" : "") << "}\n"
     << "bodies:\n  - {shape: box, lower: [0.35, 0.02], upper: [0.65, 0.32], material: sand, particles_per_cell: 4, "
        "temperature: 320}\n"
     << "boundaries: {default: {type: separating, friction: 0.5}, y_lower: {type: sticky"
     << (effects.find("heat") != std::string::npos ? ", temperature: 400" : "") << "}}\n"
     << "output: {write: false}\n";
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  PetscInt n = 100, steps = 200;
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-n", &n, nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-steps", &steps, nullptr));
  int rank, size;
  CALDERA_MPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  CALDERA_MPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  struct Case {
    const char* name;
    std::string effects;
    bool tables;
  };
  const std::string base = "mechanics, gravity, plasticity";
  const std::vector<Case> cases = {
      {"mechanics only", base, false},
      {"+ heat (uniform k)", base + ", heat", false},
      {"+ heat + tables", base + ", heat", true},
      {"+ heat + thermal_expansion", base + ", heat, thermal_expansion", false},
      {"+ heat + plastic_heating", base + ", heat, plastic_heating", false},
      {"+ heat + phase_change", base + ", heat, phase_change", false},
      {"everything", base + ", heat, thermal_expansion, plastic_heating, phase_change", true},
  };
  const std::vector<Stage> shown = {Stage::Activate, Stage::P2G, Stage::Halo, Stage::Grid, Stage::Heat,
                                    Stage::G2P, Stage::Migration, Stage::Stress, Stage::Plasticity,
                                    Stage::Couplings};
  double reference = 0;
  if (rank == 0) {
    std::printf("bench_effects: 2D sand column, dx = 1/%d, %d steps after 5 warm-up steps, %d rank(s)\n",
                static_cast<int>(n), static_cast<int>(steps), size);
    std::printf("%-28s %9s %8s %8s", "effects", "particles", "ms/step", "x mech");
    for (Stage s : shown) std::printf(" %10s", stageName(s));
    std::printf("   (share of the step, %%)\n");
  }
  for (const Case& c : cases) {
    Simulation<2> sim(PETSC_COMM_WORLD, parseScene(scene(static_cast<int>(n), c.effects, c.tables), "bench_effects"));
    for (int k = 0; k < 5; ++k) sim.step(sim.stableTimeStep());
    double before[static_cast<int>(Stage::Count)];
    for (int s = 0; s < static_cast<int>(Stage::Count); ++s) before[s] = sim.timers().seconds(static_cast<Stage>(s));
    const double dt = sim.stableTimeStep();  // a fixed dt: every case does the same steps
    const double start = MPI_Wtime();
    for (PetscInt k = 0; k < steps; ++k) sim.step(dt);
    double local = MPI_Wtime() - start, wall = 0;
    CALDERA_MPI(MPI_Allreduce(&local, &wall, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
    double stage[static_cast<int>(Stage::Count)], worst[static_cast<int>(Stage::Count)];
    for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
      stage[s] = sim.timers().seconds(static_cast<Stage>(s)) - before[s];
    CALDERA_MPI(MPI_Allreduce(stage, worst, static_cast<int>(Stage::Count), MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
    const Totals t = sim.totals();
    const double perStep = 1e3 * wall / steps;
    if (reference == 0) reference = perStep;
    if (rank == 0) {
      std::printf("%-28s %9ld %8.3f %8.2f", c.name, static_cast<long>(t.particles), perStep, perStep / reference);
      for (Stage s : shown) std::printf(" %10.1f", 100 * worst[static_cast<int>(s)] / wall);
      std::printf("\n");
    }
  }
  PetscCall(PetscFinalize());
  return 0;
}
