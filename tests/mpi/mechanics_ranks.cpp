// 1 rank against 2 ranks on the same scene: an elastic block thrown down onto a separating floor
// with friction (gravity on), 20 steps of a fixed dt, 2D (~2100 particles) and 3D (~2700); 2D also
// with flip_blend 0.99.
// The 1-rank run is on rank 0's own communicator (rank 1 waits), the 2-rank run on
// PETSC_COMM_WORLD. Checked:
//   - every step of the 2-rank run: the gathered ids are exactly 0 .. N-1 (migration loses and
//     duplicates nothing);
//   - Simulation::particlesMigrated() > 0 in the 2-rank run (the body crosses the partition);
//   - after 20 steps: total mass and momentum agree to 1e-12 relative, every particle's position to
//     1e-10 and velocity to 1e-10 (relative to the speed scale) after sorting by id.
#include "../support/mechanics_scenes.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

namespace caldera {
using namespace caldera::testing;
namespace {

template <int D>
Scene dropScene(double flip) {
  SceneText t;
  t.flipBlend = flip;
  t.dimension = D;
  t.kernel = 2;
  t.gravity = true;
  t.materials = jelly("fixed_corotated", 1.0e5, 0.3);
  t.boundaries = "{default: {type: separating, friction: 0.2}}";
  if constexpr (D == 2) {
    t.domain = "{lower: [0, 0], upper: [1, 1], dx: 0.01}";
    t.bodies = "  - {shape: box, lower: [0.39, 0.03], upper: [0.61, 0.27], material: jelly, particles_per_cell: 4, velocity: [0.5, -4.0]}\n";
  } else {
    t.domain = "{lower: [0, 0, 0], upper: [0.6, 0.6, 0.6], dx: 0.02}";
    t.bodies = "  - {shape: box, lower: [0.23, 0.05, 0.23], upper: [0.37, 0.19, 0.37], material: jelly, velocity: [0.5, -4.0, 0.3]}\n";
  }
  return t.parse("drop-ranks");
}

struct Result {
  Totals totals;
  std::vector<ParticleRecord> particles;  // rank 0 only
  std::size_t migrated = 0;
  bool idsOk = true;
};

template <int D>
Result run(MPI_Comm comm, const Scene& scene, double dt, int steps) {
  Simulation<D> sim(comm, scene);
  Result r;
  int rank, size;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const Index n = sim.totals().particles;
  for (int s = 0; s < steps; ++s) {
    sim.step(dt);
    // Every step: the id set is exactly 0 .. N-1.
    const auto all = gatherById<D>(sim, comm);
    if (rank == 0) {
      bool ok = static_cast<Index>(all.size()) == n;
      for (std::size_t k = 0; ok && k < all.size(); ++k) ok = all[k].id == static_cast<long>(k);
      EXPECT_TRUE(ok) << size << " rank(s), step " << s + 1 << ": " << all.size() << " particles, expected " << n;
      r.idsOk &= ok;
    }
  }
  r.totals = sim.totals();
  r.particles = gatherById<D>(sim, comm);
  unsigned long local = sim.particlesMigrated(), global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_UNSIGNED_LONG, MPI_SUM, comm);
  r.migrated = global;
  unsigned long escaped = sim.particlesEscaped(), anyEscaped = 0;
  MPI_Allreduce(&escaped, &anyEscaped, 1, MPI_UNSIGNED_LONG, MPI_SUM, comm);
  EXPECT_EQ(anyEscaped, 0u);
  return r;
}

template <int D>
void compareRanks(double flip = -1) {
  int rank, size;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  ASSERT_EQ(size, 2) << "run with 2 ranks";
  const Scene scene = dropScene<D>(flip);
  const double dt = 2.0e-4;  // below the CFL step of the initial state (~2.5e-4 in 2D)
  const int steps = 20;

  MPI_Comm self;
  MPI_Comm_split(PETSC_COMM_WORLD, rank, 0, &self);
  Result one;
  if (rank == 0) one = run<D>(self, scene, dt, steps);
  MPI_Barrier(PETSC_COMM_WORLD);
  MPI_Comm_free(&self);
  const Result two = run<D>(PETSC_COMM_WORLD, scene, dt, steps);

  EXPECT_GT(two.migrated, 0u) << "no particle crossed the partition: the scene does not test migration";
  if (rank != 0) return;
  std::printf("%dD: %lld particles, %zu migrations in the 2-rank run\n", D,
              static_cast<long long>(two.totals.particles), two.migrated);
  EXPECT_EQ(one.totals.particles, two.totals.particles);
  EXPECT_NEAR(one.totals.mass, two.totals.mass, 1e-12 * one.totals.mass);
  const double pScale = one.totals.momentum.norm();
  EXPECT_LT((one.totals.momentum - two.totals.momentum).norm(), 1e-12 * pScale)
      << "momentum " << one.totals.momentum.transpose() << " vs " << two.totals.momentum.transpose();
  // The body has hit the floor by now: its vertical momentum is no longer that of free fall.
  const double freeFall = one.totals.mass * (-4.0 - 9.81 * steps * dt);
  EXPECT_GT(one.totals.momentum[1] - freeFall, 1e-3 * std::abs(freeFall)) << "the floor was not reached";
  ASSERT_EQ(one.particles.size(), two.particles.size());
  double dxMax = 0, dvMax = 0;
  for (std::size_t k = 0; k < one.particles.size(); ++k) {
    ASSERT_EQ(one.particles[k].id, two.particles[k].id);
    for (int a = 0; a < D; ++a) {
      dxMax = std::max(dxMax, std::abs(one.particles[k].x[a] - two.particles[k].x[a]));
      dvMax = std::max(dvMax, std::abs(one.particles[k].v[a] - two.particles[k].v[a]));
    }
  }
  std::printf("%dD: max |x1 - x2| %.2e m, max |v1 - v2| %.2e m/s, rel momentum diff %.2e\n", D, dxMax, dvMax,
              (one.totals.momentum - two.totals.momentum).norm() / pScale);
  EXPECT_LT(dxMax, 1e-10);
  EXPECT_LT(dvMax, 1e-10 * 4.0);
}

TEST(MechanicsRanks, OneRankEqualsTwoRanks2D) { compareRanks<2>(); }
TEST(MechanicsRanks, OneRankEqualsTwoRanks3D) { compareRanks<3>(); }
// G2P's FLIP part reads the pre-update grid velocity on ghost nodes too.
TEST(MechanicsRanks, OneRankEqualsTwoRanks2DFlip) { compareRanks<2>(0.99); }

}  // namespace
}  // namespace caldera
