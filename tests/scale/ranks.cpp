// Caldera at more ranks than cores: run on 8 and 16 ranks (label `scale`, oversubscribed). The
// scene is the elastic block of tests/mpi/mechanics_ranks.cpp thrown onto a rough floor, on blocks
// of 2 nodes per edge so that 16 ranks still own several blocks each (2D ~2100 particles, 3D ~2700).
// Ranks that wait for a run on fewer ranks sleep in a non-blocking barrier (a spinning MPI barrier
// would take the two cores from the ranks at work). Checked, 2D and 3D:
//   - ManyRanksEqualOneRank: 40 steps of a fixed dt on P ranks with rebalance_threshold 1 (the
//     check every 20 steps repartitions whenever the particle-count cost is uneven) against the
//     same steps on 1 rank: particles, mass and momentum to 1e-12 relative, every particle's
//     position to 1e-10 m and velocity to 4e-10 m/s, as 1 vs 2 ranks in mechanics_ranks. At
//     least one automatic rebalance happened and moved particles.
//     Every step, on every rank: the ranks of the halo are exactly the owners of the blocks its
//     particles' stencils touch and the ranks whose stencils touch its blocks (computed here from
//     the gathered particles), and the ranks it migrated particles to or from are among the
//     owners of the blocks around its particles' blocks (±1 block per axis) and the ranks with
//     particles around its own blocks: the geometric neighbour set. On 16 ranks no rank talks to
//     all P-1 others.
//   - RestartAcrossRankCounts: 20 steps straight against 10 steps + checkpoint + restore + 10 steps,
//     checkpoint on P ranks and restore on 3, and checkpoint on 3 and restore on P: positions to
//     1e-12 relative, velocities to 1e-12 of the speed scale (4 m/s), as across 1 and 2 ranks in
//     tests/mpi/restart.cpp.
#include "../support/comm.hpp"
#include "../support/mechanics_scenes.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <unistd.h>

namespace caldera {
using namespace caldera::testing;
namespace {
namespace fs = std::filesystem;

// A barrier that sleeps while it waits.
void idleBarrier(MPI_Comm comm) {
  MPI_Request request;
  MPI_Ibarrier(comm, &request);
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    usleep(2000);
  }
}

constexpr double kSpeed = 4.0;  // the body's speed scale (m/s)

template <int D>
Scene dropScene(double threshold) {
  SceneText t;
  t.dimension = D;
  t.kernel = 2;
  t.gravity = true;
  t.materials = jelly("fixed_corotated", 1.0e5, 0.3);
  t.boundaries = "{default: {type: separating, friction: 0.2}}";
  if constexpr (D == 2) {
    t.domain = "{lower: [0, 0], upper: [1, 1], dx: 0.01, block_size: 2}";
    t.bodies = "  - {shape: box, lower: [0.39, 0.03], upper: [0.61, 0.27], material: jelly, particles_per_cell: 4, velocity: [0.5, -4.0]}\n";
  } else {
    t.domain = "{lower: [0, 0, 0], upper: [0.6, 0.6, 0.6], dx: 0.02, block_size: 2}";
    t.bodies = "  - {shape: box, lower: [0.09, 0.05, 0.23], upper: [0.51, 0.11, 0.37], material: jelly, velocity: [0.5, -4.0, 0.3]}\n";
  }
  std::ostringstream parallel;
  parallel << "parallel: {partitioner: sfc, rebalance_threshold: " << threshold << "}\n";
  return parseScene(t.str() + parallel.str(), "scale-drop");
}

// (block key, rank) of every block a rank's particles are in (base blocks) or their stencils touch,
// from every rank, on every rank.
struct BlockMap {
  std::vector<std::pair<BlockKey, int>> base, touched;
};

std::vector<std::pair<BlockKey, int>> allGather(MPI_Comm comm, const std::set<BlockKey>& mine) {
  std::vector<unsigned long long> keys(mine.begin(), mine.end());
  const int size = sizeOf(comm);
  int n = static_cast<int>(keys.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<unsigned long long> all(displs.back() + counts.back());
  MPI_Allgatherv(keys.data(), n, MPI_UNSIGNED_LONG_LONG, all.data(), counts.data(), displs.data(),
                 MPI_UNSIGNED_LONG_LONG, comm);
  std::vector<std::pair<BlockKey, int>> out;
  for (int r = 0; r < size; ++r)
    for (int i = displs[r]; i < displs[r] + counts[r]; ++i) out.push_back({all[i], r});
  return out;
}

template <int D>
BlockMap blockMap(Simulation<D>& sim, MPI_Comm comm) {
  const auto& g = sim.grid();
  const int width = static_cast<int>(sim.scene().kernel) + 1, log2B = g.lattice().log2B;
  std::set<BlockKey> base, touched;
  const Vec<D>* x = positions(sim);
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    const IVec<D> b = g.baseNode(x[p], width);
    base.insert(g.blockOf(b));
    for (int corner = 0; corner < (1 << D); ++corner) {  // the blocks of the stencil's corner nodes
      IVec<D> c;
      for (int a = 0; a < D; ++a) c[a] = (b[a] + ((corner >> a) & 1) * (width - 1)) >> log2B;
      touched.insert(BlockLattice<D>::key(c));
    }
  }
  return {allGather(comm, base), allGather(comm, touched)};
}

// The ranks `rank` exchanges halo data with: owners of the blocks its stencils touch, and the ranks
// whose stencils touch its blocks.
std::set<int> expectedHalo(const BlockMap& m, const Partition& owner, int rank) {
  std::set<int> out;
  for (const auto& [k, r] : m.touched) {
    const int o = owner.owner(k);
    if (r == rank && o != rank) out.insert(o);
    if (o == rank && r != rank) out.insert(r);
  }
  return out;
}

// Owners of the blocks within one block (per axis) of the blocks `rank` has particles in, and the
// ranks with particles in blocks next to blocks `rank` owns.
template <int D>
std::set<int> geometricNeighbours(const BlockMap& m, const Partition& owner, int rank) {
  std::set<int> out;
  for (const auto& [k, r] : m.base) {
    const IVec<D> c = BlockLattice<D>::coords(k);
    int shifts = 1;
    for (int a = 0; a < D; ++a) shifts *= 3;
    for (int s = 0; s < shifts; ++s) {
      IVec<D> n = c;
      bool inside = true;
      for (int a = 0, t = s; a < D; ++a, t /= 3) {
        n[a] += t % 3 - 1;
        inside = inside && n[a] >= 0;
      }
      if (!inside) continue;
      const int o = owner.owner(BlockLattice<D>::key(n));
      if (r == rank && o != rank) out.insert(o);
      if (o == rank && r != rank) out.insert(r);
    }
  }
  return out;
}

struct Run {
  Totals totals;
  std::vector<ParticleRecord> particles;  // rank 0 only
  int automaticRebalances = 0;
  long moved = 0;       // particles moved by the automatic rebalances
  int mostPeers = 0;    // most ranks one rank exchanged with in one step
};

// `steps` steps of dt; with `checkPeers`, the exchange partners of every rank are checked each step.
template <int D>
Run run(MPI_Comm comm, const Scene& scene, double dt, int steps, bool checkPeers) {
  Simulation<D> sim(comm, scene);
  const int rank = rankOf(comm);
  Run out;
  for (int s = 0; s < steps; ++s) {
    const int before = sim.rebalances();
    BlockMap map;
    Partition owner;
    if (checkPeers) {
      map = blockMap(sim, comm);
      owner = sim.partition();
    }
    sim.step(dt);
    if (sim.rebalances() > before) {
      ++out.automaticRebalances;
      out.moved += sim.lastRebalance().moved;
    }
    if (!checkPeers) continue;
    const std::set<int> halo = expectedHalo(map, owner, rank);
    const std::set<int> near = geometricNeighbours<D>(map, owner, rank);
    const std::vector<int>& haloRanks = sim.grid().haloRanks();
    EXPECT_EQ(std::vector<int>(halo.begin(), halo.end()), haloRanks) << "rank " << rank << ", step " << s + 1;
    std::set<int> peers(haloRanks.begin(), haloRanks.end());
    for (int r : sim.migrationPeers()) {
      EXPECT_TRUE(near.count(r)) << "rank " << rank << " migrated to/from rank " << r << " at step " << s + 1
                                 << ", which is not a geometric neighbour";
      peers.insert(r);
    }
    out.mostPeers = std::max(out.mostPeers, static_cast<int>(peers.size()));
  }
  int most = out.mostPeers;
  MPI_Allreduce(&most, &out.mostPeers, 1, MPI_INT, MPI_MAX, comm);
  out.totals = sim.totals();
  out.particles = gatherById<D>(sim, comm);
  return out;
}

template <int D>
void compare(const std::vector<ParticleRecord>& a, const std::vector<ParticleRecord>& b, double dxMax,
             double dvMax, bool relative, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  double dx = 0, dv = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].id, b[k].id) << what;
    double ex = 0, ev = 0, xn = 0;
    for (int i = 0; i < D; ++i) {
      ex += std::pow(a[k].x[i] - b[k].x[i], 2);
      ev += std::pow(a[k].v[i] - b[k].v[i], 2);
      xn += a[k].x[i] * a[k].x[i];
    }
    dx = std::max(dx, std::sqrt(relative ? ex / xn : ex));
    dv = std::max(dv, std::sqrt(ev));
  }
  std::printf("%dD %s: %zu particles, max %s|dx| %.2e, max |dv| %.2e m/s\n", D, what, a.size(),
              relative ? "rel " : "", dx, dv);
  EXPECT_LE(dx, dxMax) << what;
  EXPECT_LE(dv, dvMax) << what;
}

template <int D>
void manyRanksEqualOneRank() {
  MPI_Comm world = PETSC_COMM_WORLD;
  const int rank = rankOf(world), size = sizeOf(world);
  ASSERT_GE(size, 8) << "run on 8 or more ranks";
  const Scene scene = dropScene<D>(1.0);
  const double dt = 2.0e-4;
  const int steps = 40;
  const double start = MPI_Wtime();

  MPI_Comm self;
  MPI_Comm_split(world, rank, 0, &self);
  Run one;
  if (rank == 0) one = run<D>(self, scene, dt, steps, false);
  idleBarrier(world);
  MPI_Comm_free(&self);
  const Run many = run<D>(world, scene, dt, steps, true);

  EXPECT_GE(many.automaticRebalances, 1) << "no rebalance during the run";
  EXPECT_GT(many.moved, 0) << "the rebalances moved nothing: the partition never changed";
  if (size >= 16) {
    EXPECT_LT(many.mostPeers, size - 1) << "a rank talked to every other rank";
  }
  if (rank != 0) return;
  std::printf("%dD on %d ranks: %d automatic rebalance(s) moved %ld particles; at most %d exchange "
              "partners per rank and step; %.1f s\n",
              D, size, many.automaticRebalances, many.moved, many.mostPeers, MPI_Wtime() - start);
  EXPECT_EQ(one.totals.particles, many.totals.particles);
  EXPECT_NEAR(one.totals.mass, many.totals.mass, 1e-12 * one.totals.mass);
  const double pScale = one.totals.momentum.norm();
  EXPECT_LT((one.totals.momentum - many.totals.momentum).norm(), 1e-12 * pScale);
  // The body has hit the floor: its vertical momentum is no longer that of free fall.
  const double freeFall = one.totals.mass * (-kSpeed - 9.81 * steps * dt);
  EXPECT_GT(one.totals.momentum[1] - freeFall, 1e-3 * std::abs(freeFall)) << "the floor was not reached";
  compare<D>(one.particles, many.particles, 1e-10, 1e-10 * kSpeed, false, "1 rank vs P ranks");
}

TEST(Scale, ManyRanksEqualOneRank2D) { manyRanksEqualOneRank<2>(); }
TEST(Scale, ManyRanksEqualOneRank3D) { manyRanksEqualOneRank<3>(); }

// A directory every rank sees, made by rank 0 and removed at the end.
struct TempDir {
  std::string path;
  TempDir() {
    char buf[4096] = "";
    if (rankOf(PETSC_COMM_WORLD) == 0) {
      std::strncpy(buf, (fs::temp_directory_path() / "caldera-scale-XXXXXX").c_str(), sizeof buf - 1);
      if (!mkdtemp(buf)) buf[0] = 0;
    }
    MPI_Bcast(buf, sizeof buf, MPI_CHAR, 0, PETSC_COMM_WORLD);
    path = buf;
  }
  ~TempDir() {
    idleBarrier(PETSC_COMM_WORLD);
    if (rankOf(PETSC_COMM_WORLD) == 0 && !path.empty()) fs::remove_all(path);
  }
};

template <int D>
std::vector<ParticleRecord> straight(MPI_Comm comm, const Scene& scene, double dt) {
  Simulation<D> sim(comm, scene);
  for (int s = 0; s < 20; ++s) sim.step(dt);
  return gatherById<D>(sim, comm);
}

template <int D>
void firstHalf(MPI_Comm comm, const Scene& scene, double dt, const std::string& path) {
  Simulation<D> sim(comm, scene);
  for (int s = 0; s < 10; ++s) sim.step(dt);
  sim.checkpoint(path);
}

template <int D>
std::vector<ParticleRecord> secondHalf(MPI_Comm comm, const Scene& scene, double dt, const std::string& path) {
  Simulation<D> sim(comm, scene);
  sim.restore(path);
  EXPECT_EQ(sim.steps(), 10);
  for (int s = 0; s < 10; ++s) sim.step(dt);
  return gatherById<D>(sim, comm);
}

template <int D>
void restartAcrossRankCounts() {
  MPI_Comm world = PETSC_COMM_WORLD;
  const int rank = rankOf(world), size = sizeOf(world);
  ASSERT_GE(size, 8) << "run on 8 or more ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const Scene scene = dropScene<D>(1.1);
  const double dt = 2.0e-4;
  MPI_Comm three;  // ranks 0, 1, 2; the others wait
  MPI_Comm_split(world, rank < 3 ? 0 : MPI_UNDEFINED, rank, &three);

  const auto reference = straight<D>(world, scene, dt);
  firstHalf<D>(world, scene, dt, dir.path + "/many.h5");
  std::vector<ParticleRecord> on3;
  if (three != MPI_COMM_NULL) on3 = secondHalf<D>(three, scene, dt, dir.path + "/many.h5");
  idleBarrier(world);
  if (rank == 0) {
    compare<D>(reference, on3, 1e-12, 1e-12 * kSpeed, true, "checkpoint on P ranks, restore on 3");
  }

  std::vector<ParticleRecord> reference3;
  if (three != MPI_COMM_NULL) {
    reference3 = straight<D>(three, scene, dt);
    firstHalf<D>(three, scene, dt, dir.path + "/three.h5");
  }
  idleBarrier(world);
  const auto onMany = secondHalf<D>(world, scene, dt, dir.path + "/three.h5");
  if (rank == 0) {
    compare<D>(reference3, onMany, 1e-12, 1e-12 * kSpeed, true, "checkpoint on 3 ranks, restore on P");
  }
  if (three != MPI_COMM_NULL) MPI_Comm_free(&three);
}

TEST(Scale, RestartAcrossRankCounts2D) { restartAcrossRankCounts<2>(); }
TEST(Scale, RestartAcrossRankCounts3D) { restartAcrossRankCounts<3>(); }

}  // namespace
}  // namespace caldera
