// A stop signal (SIGTERM, SIGINT) during the set-up's seeding is honoured: the seeding loops stop
// early and the ranks agree, so a SIGTERM that reaches only rank 1 (raised there through the real
// handler) makes the Simulation's constructor throw StoppedDuringSetup on both ranks (caldera then
// exits 4 with nothing written) instead of seeding on, or leaving rank 0 waiting in a collective.
// Without the signal the same scene seeds every particle.
#include "core/stop_flag.hpp"
#include "scene/scene.hpp"
#include "sim/simulation.hpp"
#include "sim/stop_request.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <csignal>

namespace caldera {
namespace {

const char* kScene = R"(dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.01}
time: {end: 0.01, frames: 1}
effects: [mechanics, gravity]
materials: [{name: m, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e5, poisson_ratio: 0.3}]
bodies: [{shape: box, lower: [0.1, 0.1], upper: [0.9, 0.9], material: m, particles_per_cell: 16}]
output: {write: false}
)";

TEST(StopDuringSetup, ASignalOnOneRankStopsTheSeedingOnEvery) {
  const Scene scene = parseScene(kScene, "stop.yaml");
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  installStopHandlers();
  if (rank == 1) std::raise(SIGTERM);
  EXPECT_EQ(stopRequested(), rank == 1);
  EXPECT_THROW(Simulation<2>(PETSC_COMM_WORLD, scene), StoppedDuringSetup);
  stopFlag() = 0;
  Simulation<2> sim(PETSC_COMM_WORLD, scene);
  EXPECT_EQ(sim.totals().particles, 80 * 80 * 16);
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGINT, SIG_DFL);
}

}  // namespace
}  // namespace caldera
