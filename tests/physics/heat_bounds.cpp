// Bounds (docs/heat.md, "Bounds"): no step may take a particle temperature outside the range of
// the initial temperatures and the prescribed (wall, fixed) values. Moving bodies against a held
// floor are the hard case: FLIP increments beside the front and a quadratic H (not an M-matrix)
// undershot by 75 K before the limiter (600 K column on a 300 K floor: 224.5 K). Checked on the
// shipped scenes (the default hot column, the frozen-sand slump onto a 400 K plate) and on a hot
// elastic block dropped on a cold floor with the worst settings (quadratic heat kernel, pure FLIP),
// every step, to a tolerance of 1e-9 of the range.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>

namespace caldera {
namespace {

template <int D>
std::array<double, 2> temperatureRange(const Simulation<D>& sim) {
  const auto& P = sim.particles();
  const double* t = P.data(P.find("temperature"));
  double r[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (std::size_t p = 0; p < P.size(); ++p) {
    r[0] = std::min(r[0], t[p]);
    r[1] = std::min(r[1], -t[p]);
  }
  MPI_Allreduce(MPI_IN_PLACE, r, 2, MPI_DOUBLE, MPI_MIN, PETSC_COMM_WORLD);
  return {r[0], -r[1]};
}

// Runs `steps` steps; lo/hi: the range the scene allows. Returns the extreme temperatures seen.
std::array<double, 2> runBounded(Scene s, int steps, double lo, double hi) {
  s.write_output = false;
  Simulation<2> sim(PETSC_COMM_WORLD, s);
  std::array<double, 2> seen = temperatureRange(sim);
  const double tol = 1e-9 * (hi - lo);
  for (int n = 0; n < steps; ++n) {
    sim.step(sim.stableTimeStep());
    const auto r = temperatureRange(sim);
    seen = {std::min(seen[0], r[0]), std::max(seen[1], r[1])};
    if (r[0] < lo - tol || r[1] > hi + tol) {
      ADD_FAILURE() << s.file << ": step " << n << " temperatures " << r[0] << " .. " << r[1] << " K leave " << lo
                    << " .. " << hi << " K";
      break;
    }
  }
  std::printf("%s: %d steps, temperatures %.6f .. %.6f K (allowed %.1f .. %.1f K)\n", s.file.c_str(), steps, seen[0],
              seen[1], lo, hi);
  return seen;
}

}  // namespace

TEST(HeatBounds, DefaultScene) {
  const auto seen = runBounded(loadScene(std::string(CALDERA_SOURCE_DIR) + "/configs/scenes/default.yaml"), 400, 300, 600);
  EXPECT_LT(seen[0], 599.0) << "the column did not cool: the check saw nothing";
}

TEST(HeatBounds, FrozenSandSlump) {
  const auto seen =
      runBounded(loadScene(std::string(CALDERA_SOURCE_DIR) + "/configs/scenes/frozen-sand-slump-2d.yaml"), 400, 260, 400);
  EXPECT_GT(seen[1], 261.0) << "the plate did not heat the column: the check saw nothing";
}

// Worst case: quadratic heat kernel and pure FLIP on a hot elastic block that falls onto a cold floor.
TEST(HeatBounds, HotBlockOnColdFloorQuadraticFlip) {
  std::ostringstream os;
  os << "dimension: 2\ndomain: {lower: [0, 0], upper: [0.4, 0.3], dx: 0.01}\nkernel: quadratic\n"
     << "time: {end: 1.0, cfl: 0.4, dt_max: 2.0e-4}\neffects: [mechanics, gravity, heat]\nmaterials:\n"
     << "  - {name: m, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e5, poisson_ratio: 0.3,\n"
     << "     specific_heat: 800, conductivity: 400}\n"
     << "bodies:\n  - {shape: box, lower: [0.1, 0.03], upper: [0.3, 0.13], material: m, particles_per_cell: 4,\n"
     << "     velocity: [0, -1], temperature: 600}\n"
     << "boundaries: {default: {type: slip}, y_lower: {type: sticky, temperature: 300}}\n"
     << "heat: {kernel: quadratic, transfer: flip}\noutput: {write: false}\n";
  const auto seen = runBounded(parseScene(os.str(), "hot-block.yaml"), 300, 300, 600);
  EXPECT_LT(seen[0], 590.0) << "the block did not cool: the check saw nothing";
}

}  // namespace caldera
