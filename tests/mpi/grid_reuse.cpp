// Grid reuse is exact: Simulation rebuilds the grid (activation + canonical sort) only when a
// particle changed its base block or the neighbour blocks its stencil reaches, or particles changed
// rank. A sand column collapsing on 2 ranks (2D and 3D, particles cross the partition) is run
// twice, reusing the grid and rebuilding it every step. Checked after every step: every particle
// field on every rank is bitwise the same in both runs, in the same order; the reusing run
// skipped rebuilds (fewer than half the steps) and the other rebuilt every step; particles migrated.
// A rebalance half-way changes the partition in both.
#include "scene/scene.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstring>
#include <sstream>

namespace caldera {
namespace {

template <int D>
Scene sandColumn() {
  std::ostringstream os;
  os << "dimension: " << D << "\n";
  if constexpr (D == 2) {
    os << "domain: {lower: [0, 0], upper: [1, 0.5], dx: 0.01}\n";
  } else {
    os << "domain: {lower: [0, 0, 0], upper: [0.6, 0.4, 0.6], dx: 0.02}\n";
  }
  os << "time: {end: 1, cfl: 0.4, dt_max: 2.0e-4}\n"
     << "effects: [mechanics, gravity, plasticity]\n"
     << "materials:\n  - {name: sand, model: stvk_hencky, density: 2200, youngs_modulus: 3.537e5, "
        "poisson_ratio: 0.3, friction_angle_deg: 30}\n";
  if constexpr (D == 2) {
    os << "bodies:\n  - {shape: box, lower: [0.4, 0.03], upper: [0.6, 0.33], material: sand, particles_per_cell: 4}\n";
  } else {
    os << "bodies:\n  - {shape: box, lower: [0.22, 0.06, 0.22], upper: [0.38, 0.3, 0.38], material: sand}\n";
  }
  // No rebalance from the measured step cost (wall time differs between the two runs); the test
  // asks for one at a fixed step instead.
  os << "boundaries: {default: {type: separating, friction: 0.5}}\n"
     << "parallel: {rebalance_threshold: 1.0e9}\noutput: {write: false}\n";
  return parseScene(os.str(), "grid-reuse");
}

// A small elastic body thrown into the floor corner: few particles, so steps where a leading
// particle's stencil reaches a new block while no particle changes block are common.
Scene thrownBody() {
  return parseScene("dimension: 2\ndomain: {lower: [0, 0], upper: [0.4, 0.4], dx: 0.01}\n"
                    "time: {end: 1, cfl: 0.4, dt_max: 2.0e-4}\neffects: [mechanics, gravity]\n"
                    "materials:\n  - {name: jelly, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e5, "
                    "poisson_ratio: 0.3}\n"
                    "bodies:\n  - {shape: box, lower: [0.2, 0.05], upper: [0.23, 0.08], material: jelly, "
                    "particles_per_cell: 4, velocity: [3.0, -2.0]}\n"
                    "boundaries: {default: {type: separating, friction: 0.5}}\n"
                    "parallel: {rebalance_threshold: 1.0e9}\noutput: {write: false}\n",
                    "grid-reuse-thrown");
}

template <int D>
void reuseIsExact(const Scene& scene = sandColumn<D>()) {
  Simulation<D> reuse(PETSC_COMM_WORLD, scene), rebuild(PETSC_COMM_WORLD, scene);
  rebuild.rebuildGridEveryStep(true);
  const int steps = 150;
  for (int s = 1; s <= steps; ++s) {
    const double dt = reuse.stableTimeStep();
    ASSERT_EQ(dt, rebuild.stableTimeStep()) << D << "D step " << s;
    reuse.step(dt);
    rebuild.step(dt);
    if (s == steps / 2) reuse.rebalance(), rebuild.rebalance();  // a new partition forces a rebuild
    const auto& a = reuse.particles().fields();
    const auto& b = rebuild.particles().fields();
    ASSERT_EQ(reuse.particles().size(), rebuild.particles().size()) << D << "D step " << s;
    for (std::size_t f = 0; f < a.size(); ++f)
      ASSERT_TRUE(a[f].values.size() == b[f].values.size() && a[f].integers == b[f].integers &&
                  0 == std::memcmp(a[f].values.data(), b[f].values.data(), a[f].values.size() * sizeof(double)))
          << D << "D step " << s << ": field " << a[f].name << " differs";
  }
  unsigned long migrated = reuse.particlesMigrated(), total = 0;
  MPI_Allreduce(&migrated, &total, 1, MPI_UNSIGNED_LONG, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_GT(total, 0u) << "the body must cross the partition";
  EXPECT_EQ(rebuild.gridRebuilds(), steps + 1);  // the constructor's and one per step
  EXPECT_LT(reuse.gridRebuilds(), steps / 2);
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank == 0)
    std::printf("%dD: %d steps, %ld grid rebuilds with reuse, %lu particles migrated\n", D, steps,
                reuse.gridRebuilds(), total);
}

TEST(GridReuse, BitwiseEqualToRebuilding2D) { reuseIsExact<2>(); }
TEST(GridReuse, BitwiseEqualToRebuilding3D) { reuseIsExact<3>(); }
TEST(GridReuse, BitwiseEqualToRebuildingThrownBody) { reuseIsExact<2>(thrownBody()); }

}  // namespace
}  // namespace caldera
