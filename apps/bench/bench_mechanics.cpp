// Benchmark: a 3D elastic (or sand) body on an N^3 grid with 8 particles per cell, float64.
// Prints particle-steps per second, the share of each stage and bytes per particle.
//   mpirun -n 2 build/apps/bench_mechanics [-n 64] [-steps 20] [-model fixed_corotated|unilateral_quartic] [-fill 0.5]
//   build/apps/bench_mechanics -scene column [-model stvk_hencky|unilateral_quartic]
// -scene block (default): a fill^3 block at y = 0.1, E = 1e5 Pa, rho = 1000.
// -scene column: the sand column of the Taichi comparison (docs/performance.md): a
// 0.375 x 0.5 x 0.375 m column on the floor of [0,1]^3, E = 3.537e5 Pa, nu = 0.3, rho = 2200,
// friction angle 30 deg, dt = 0.4 dx / (c_P + 3 m/s) (147,456 particles at n = 64).
#include "scene/scene.hpp"
#include "sim/simulation.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

using namespace caldera;

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  PetscInt n = 64, steps = 20;
  PetscReal fill = 0.5;
  char model[64] = "", sceneName[64] = "block";
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-n", &n, nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-steps", &steps, nullptr));
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-fill", &fill, nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-model", model, sizeof model, nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-scene", sceneName, sizeof sceneName, nullptr));
  const std::string scene = sceneName;
  if (scene != "block" && scene != "column") {
    std::cerr << "bench_mechanics: -scene " << scene << ": expected block or column\n";
    PetscCall(PetscFinalize());
    return 2;
  }
  const bool column = scene == "column";
  const std::string m = *model ? model : column ? "stvk_hencky" : "fixed_corotated";
  const auto known = std::find(modelNames().begin(), modelNames().end(), m);  // else parseScene says so
  const bool sand = known != modelNames().end() && isHencky(static_cast<Model>(known - modelNames().begin()));
  const double dx = 1.0 / n;
  std::ostringstream yaml;
  yaml << std::setprecision(17) << "dimension: 3\n"
       << "domain: {lower: [0, 0, 0], upper: [1, 1, 1], dx: " << dx << "}\n";
  if (column) {
    const double E = 3.537e5, nu = 0.3, rho = 2200;
    const double mu = E / (2 * (1 + nu)), lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
    const double dt = 0.4 * dx / (std::sqrt((lambda + 2 * mu) / rho) + 3.0);
    const double lo = 0.5 - 0.1875, hi = 0.5 + 0.1875, floor = 3 * dx;
    yaml << "time: {end: 1, frames: 1, cfl: 0.4, dt_max: " << dt << "}\n"
         << "effects: [mechanics, gravity" << (sand ? ", plasticity" : "") << "]\n"
         << "materials:\n  - {name: m, model: " << m << ", density: " << rho << ", youngs_modulus: " << E
         << ", poisson_ratio: " << nu << (sand ? ", friction_angle_deg: 30" : "") << "}\n"
         << "bodies:\n  - {shape: box, lower: [" << lo << ", " << floor << ", " << lo << "], upper: [" << hi << ", "
         << floor + 0.5 << ", " << hi << "], material: m, particles_per_cell: 8}\n";
  } else {
    const double lo = 0.5 - fill / 2, hi = 0.5 + fill / 2;
    yaml << "time: {end: 1, frames: 1, cfl: 0.4, dt_max: 1.0e-4}\n"
         << "effects: [mechanics, gravity" << (sand ? ", plasticity" : "") << "]\n"
         << "materials:\n  - {name: m, model: " << m << ", density: 1000, youngs_modulus: 1.0e5, poisson_ratio: 0.3"
         << (sand ? ", friction_angle_deg: 30" : "") << "}\n"
         << "bodies:\n  - {shape: box, lower: [" << lo << ", " << 0.1 << ", " << lo << "], upper: [" << hi << ", "
         << 0.1 + fill << ", " << hi << "], material: m, particles_per_cell: 8}\n";
  }
  yaml << "output: {write: false}\n";
  int rank, size;
  CALDERA_MPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  CALDERA_MPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  {
    Simulation<3> sim(PETSC_COMM_WORLD, parseScene(yaml.str(), "bench_mechanics"));
    sim.step(sim.stableTimeStep());  // warm-up: first allocation of the grid
    const Totals t0 = sim.totals();
    const double start = MPI_Wtime();
    for (PetscInt s = 0; s < steps; ++s) sim.step(sim.stableTimeStep());
    const double seconds = MPI_Wtime() - start;
    if (rank == 0) {
      const double ps = static_cast<double>(t0.particles) * steps;
      std::cout << "bench_mechanics: " << scene << ", " << m << ", grid " << n << "^3, " << t0.particles << " particles, " << steps
                << " steps on " << size << " rank(s)\n"
                << "  particle-steps/s        " << ps / seconds << "\n"
                << "  particle-steps/s/rank   " << ps / seconds / size << "\n"
                << "  seconds per step        " << seconds / steps << "\n"
                << "  particle state          " << sim.particles().wordsPerParticle() * 8 << " bytes/particle\n"
                << "  grid rebuilds           " << sim.gridRebuilds() << " (constructor and " << steps + 1 << " steps)\n";
      std::cout << sim.summary();
    } else {
      (void)sim.summary();  // collective
    }
  }
  PetscCall(PetscFinalize());
  return 0;
}
