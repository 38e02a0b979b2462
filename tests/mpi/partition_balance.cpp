// METIS rebalancing on 2 ranks, on the shipped sand pile (configs/scenes/sand-pile-2d.yaml; the
// test replaces its `parallel` and `output` lines: rebalance_threshold 1e9 so that only explicit
// rebalance() calls repartition, and no output). Checked:
//   - SandPileIsBalancedAndCutsLessThanTheCurve: the sand is thrown down at 2 m/s, lands at
//     ~0.05 s and spreads; at 0.08 s (~600 steps at the CFL dt) rebalance() with METIS gives
//     imbalance_after <= 1.05 (max/mean block weight); the edge cut of METIS and of the
//     space-filling-curve split of the same blocks are printed and METIS <= 1.05 x SFC; the ids
//     are exactly 0..N-1 after it; total mass unchanged to 1e-12 (a plain sum in another order); the report's edge cut equals
//     partitionQuality() of an independent metisOwners() of the same blocks. The distributed
//     partitionQuality() agrees with a count made here from the gathered blocks, and the
//     distributed curve split has the cuts of a serial split of the gathered blocks.
//   - RebalanceInTheMiddleChangesNothingPhysical: the sand thrown down at 3 m/s (so that blocks are
//     vacated and new ones activated), 200 steps straight against 200 steps with rebalance() after
//     step 100 (moved > 0, so the partition really changed), on the same dt sequence. After
//     each: ids exactly 0..N-1; at the end every particle's mass equal exactly (the total to 1e-12:
//     totals() is a plain sum, taken in another order), momentum to 1e-12 relative,
//     positions to 1e-12 relative and velocities to 1e-12 of the speed scale, after sorting by id.
//   - SameSceneTwiceIsBitwise: the sand thrown down at 3 m/s with rebalance_threshold 1.02, so that
//     the automatic check (every 20 steps) repartitions during the run; 200 steps at the CFL dt,
//     twice. Both runs rebalanced (more than the constructor's METIS call), equally often, and every
//     particle's position, velocity and mass, sorted by id, is bitwise equal (issue 10: the
//     decision came from wall-clock times before, so two runs differed).
#include "../support/comm.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "parallel/metis_partition.hpp"
#include "parallel/partition.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace caldera {
using testing::rankOf;
using testing::sizeOf;
namespace {

// The shipped sand pile with the test's parallel/output settings; `bodyVelocity` (YAML vector or
// empty) is inserted into the body.
Scene sandPile(const std::string& partitioner, const std::string& bodyVelocity = "", double threshold = 1e9) {
  const std::string path = std::string(CALDERA_SOURCE_DIR) + "/configs/scenes/sand-pile-2d.yaml";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::ostringstream os;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("parallel:", 0) == 0 || line.rfind("output:", 0) == 0) continue;
    if (!bodyVelocity.empty() && line.find("shape: box") != std::string::npos) {
      const auto close = line.rfind('}');
      line = line.substr(0, close) + ", velocity: " + bodyVelocity + "}";
    }
    os << line << "\n";
  }
  os << "parallel: {partitioner: " << partitioner << ", rebalance_threshold: " << threshold << "}\n"
     << "output: {write: false}\n";
  return parseScene(os.str(), "sand-pile-2d-test");
}

// id, x, v of every particle, sorted by id, on rank 0 (collective).
struct Record {
  long id;
  double x[2], v[2], m;
};

std::vector<Record> gatherById(Simulation<2>& sim, MPI_Comm comm) {
  const auto& P = sim.particles();
  const std::int64_t* id = P.integers(P.id);
  const double* x = P.data(P.x);
  const double* v = P.data(P.v);
  const double* m = P.data(P.mass);
  std::vector<double> mine;
  for (std::size_t p = 0; p < P.size(); ++p) {
    mine.push_back(id[p]);
    for (int a = 0; a < 2; ++a) mine.push_back(x[2 * p + a]);
    for (int a = 0; a < 2; ++a) mine.push_back(v[2 * p + a]);
    mine.push_back(m[p]);
  }
  const int size = sizeOf(comm), rank = rankOf(comm);
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<double> all;
  if (rank == 0) {
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    all.resize(displs[size - 1] + counts[size - 1]);
  }
  MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, comm);
  std::vector<Record> out;
  for (std::size_t k = 0; k + 6 <= all.size(); k += 6)
    out.push_back({std::lround(all[k]), {all[k + 1], all[k + 2]}, {all[k + 3], all[k + 4]}, all[k + 5]});
  std::sort(out.begin(), out.end(), [](const Record& a, const Record& b) { return a.id < b.id; });
  return out;
}

// Exactly the ids 0..n-1, each once (rank 0 decides; the result is broadcast).
bool idsExact(Simulation<2>& sim, MPI_Comm comm, Index n) {
  const auto all = gatherById(sim, comm);
  int ok = 1;
  if (rankOf(comm) == 0) {
    ok = static_cast<Index>(all.size()) == n;
    for (std::size_t k = 0; ok && k < all.size(); ++k) ok = all[k].id == static_cast<long>(k);
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm);
  return ok != 0;
}

// This rank's part of the (block, particle count) list the Simulation partitions: the blocks of
// its particles' base nodes.
std::vector<std::pair<BlockKey, double>> localBlocks(Simulation<2>& sim) {
  const int width = static_cast<int>(sim.scene().kernel) + 1;
  const auto& P = sim.particles();
  const Vec<2>* x = P.as<Vec<2>>(P.x);
  std::unordered_map<BlockKey, double> w;
  for (std::size_t p = 0; p < P.size(); ++p) w[sim.grid().blockOf(sim.grid().baseNode(x[p], width))] += 1;
  return {w.begin(), w.end()};
}

// The curve split of the gathered blocks, serially: cut r follows the block whose running cost
// reaches r/ranks of the total.
std::vector<BlockKey> serialCuts(const std::vector<std::pair<BlockKey, double>>& blocks, int ranks) {
  double total = 0, running = 0;
  for (const auto& b : blocks) total += blockCost(b.second);
  std::vector<BlockKey> cuts;
  for (const auto& b : blocks) {
    running += blockCost(b.second);
    while (static_cast<int>(cuts.size()) < ranks - 1 && running >= total * (cuts.size() + 1) / ranks)
      cuts.push_back(b.first + 1);
  }
  return cuts;
}

// Imbalance and edge cut counted directly from the gathered blocks (the reference for the
// distributed partitionQuality).
PartitionQuality countedQuality(const std::vector<std::pair<BlockKey, double>>& blocks, const Partition& partition,
                                int ranks, int face) {
  std::vector<double> load(ranks, 0);
  std::unordered_map<BlockKey, int> owner;
  for (const auto& b : blocks) {
    owner[b.first] = partition.owner(b.first);
    load[owner[b.first]] += blockCost(b.second);
  }
  PartitionQuality q;
  double total = 0;
  for (double l : load) total += l;
  q.imbalance = *std::max_element(load.begin(), load.end()) / (total / ranks);
  for (const auto& b : blocks) {
    const IVec<2> c = BlockLattice<2>::coords(b.first);
    for (int a = 0; a < 2; ++a) {
      IVec<2> n = c;
      n[a] += 1;
      auto it = owner.find(BlockLattice<2>::key(n));
      if (it != owner.end() && it->second != owner[b.first]) q.edge_cut += face;
    }
  }
  q.blocks = static_cast<Index>(blocks.size());
  return q;
}

TEST(PartitionBalance, SandPileIsBalancedAndCutsLessThanTheCurve) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  ASSERT_EQ(sizeOf(comm), 2) << "run on 2 ranks";
  const Scene scene = sandPile("metis", "[0, -2]");  // thrown down so that it lands sooner (~0.05 s)
  Simulation<2> sim(comm, scene);
  const Totals t0 = sim.totals();
  ASSERT_TRUE(idsExact(sim, comm, t0.particles));
  const RebalanceReport initial = sim.lastRebalance();  // the constructor's SFC -> METIS repartition
  while (sim.time() < 0.08) sim.step(sim.stableTimeStep());
  const Totals t1 = sim.totals();
  // The sand is on the floor by now: its vertical momentum is far from that of free fall.
  EXPECT_GT(t1.momentum[1], 0.5 * t1.mass * (-2.0 - 9.81 * sim.time()));

  const auto local = localBlocks(sim);
  const auto blocks = Partition::gather(comm, local);
  const RebalanceReport r = sim.rebalance();
  const int face = sim.grid().nodesPerBlock() / sim.grid().lattice().B;
  const Partition sfc = Partition::spaceFillingCurve(comm, local);
  const PartitionQuality qs = partitionQuality<2>(comm, local, sfc, face);
  EXPECT_EQ(sfc.cuts(), serialCuts(blocks, 2));
  Partition metis = sfc;
  metis.assign(metisOwners<2>(comm, blocks, sfc, face));
  const PartitionQuality qm = partitionQuality<2>(comm, local, metis, face);
  for (const Partition* p : std::vector<const Partition*>{&sfc, &metis}) {
    const PartitionQuality distributed = partitionQuality<2>(comm, local, *p, face);
    const PartitionQuality counted = countedQuality(blocks, *p, 2, face);
    EXPECT_DOUBLE_EQ(distributed.imbalance, counted.imbalance);
    EXPECT_EQ(distributed.edge_cut, counted.edge_cut);
    EXPECT_EQ(distributed.blocks, counted.blocks);
  }
  if (rankOf(comm) == 0)
    std::printf("sand pile, %lld particles, %lld blocks, after %ld steps (t = %.3f s):\n"
                "  constructor SFC->METIS: imbalance %.4f -> %.4f, moved %lld, %.2e s\n"
                "  rebalance():            imbalance %.4f -> %.4f, edge cut %.0f, moved %lld, %.2e s\n"
                "  METIS: imbalance %.4f, edge cut %.0f halo nodes\n"
                "  SFC:   imbalance %.4f, edge cut %.0f halo nodes  (METIS/SFC = %.3f)\n",
                static_cast<long long>(t1.particles), static_cast<long long>(qm.blocks), sim.steps(), sim.time(),
                initial.imbalance_before, initial.imbalance_after, static_cast<long long>(initial.moved),
                initial.seconds, r.imbalance_before, r.imbalance_after, r.edge_cut,
                static_cast<long long>(r.moved), r.seconds, qm.imbalance, qm.edge_cut, qs.imbalance, qs.edge_cut,
                qm.edge_cut / qs.edge_cut);
  EXPECT_LE(r.imbalance_after, 1.05);
  EXPECT_LE(r.edge_cut, 1.05 * qs.edge_cut) << "METIS cuts more than the space-filling curve";
  EXPECT_DOUBLE_EQ(r.edge_cut, qm.edge_cut) << "the report's cut is not that of METIS on the same blocks";
  EXPECT_GT(r.edge_cut, 0);
  EXPECT_TRUE(idsExact(sim, comm, t0.particles)) << "rebalance lost or duplicated particles";
  const Totals t2 = sim.totals();
  EXPECT_EQ(t2.particles, t0.particles);
  // The same particles summed in another order (totals() is a plain sum: n eps ~ 1e-12).
  EXPECT_NEAR(t2.mass, t1.mass, 1e-12 * t1.mass);
}

// One run of `steps` steps with the dt sequence `dts` (computed and stored when empty); a
// rebalance() after step `rebalanceAfter` (0 = none).
struct RunResult {
  Totals totals;
  std::vector<Record> particles;
  RebalanceReport report;
};

RunResult runSteps(MPI_Comm comm, const Scene& scene, std::vector<double>& dts, int steps, int rebalanceAfter) {
  Simulation<2> sim(comm, scene);
  const Index n = sim.totals().particles;
  RunResult out;
  const bool record = dts.empty();
  for (int s = 0; s < steps; ++s) {
    if (record) dts.push_back(sim.stableTimeStep());
    sim.step(dts[s]);
    if (s + 1 == rebalanceAfter) {
      out.report = sim.rebalance();
      EXPECT_TRUE(idsExact(sim, comm, n)) << "after the rebalance";
    }
  }
  EXPECT_TRUE(idsExact(sim, comm, n)) << "at the end";
  unsigned long escaped = sim.particlesEscaped(), any = 0;
  MPI_Allreduce(&escaped, &any, 1, MPI_UNSIGNED_LONG, MPI_SUM, comm);
  EXPECT_EQ(any, 0u);
  out.totals = sim.totals();
  out.particles = gatherById(sim, comm);
  return out;
}

TEST(PartitionBalance, RebalanceInTheMiddleChangesNothingPhysical) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  ASSERT_EQ(sizeOf(comm), 2) << "run on 2 ranks";
  const Scene scene = sandPile("metis", "[0, -3]");
  const int steps = 200;
  std::vector<double> dts;
  const RunResult a = runSteps(comm, scene, dts, steps, 0);
  const RunResult b = runSteps(comm, scene, dts, steps, steps / 2);
  EXPECT_GT(b.report.moved, 0) << "the rebalance moved nothing: the test does not test it";
  if (rankOf(comm) != 0) return;
  EXPECT_EQ(a.totals.particles, b.totals.particles);
  EXPECT_NEAR(a.totals.mass, b.totals.mass, 1e-12 * a.totals.mass);  // a plain sum in another order
  const double speed = 3.0;
  const double pScale = a.totals.mass * speed;
  const double dp = (a.totals.momentum - b.totals.momentum).norm();
  EXPECT_LE(dp, 1e-12 * pScale) << a.totals.momentum.transpose() << " vs " << b.totals.momentum.transpose();
  ASSERT_EQ(a.particles.size(), b.particles.size());
  double dxRel = 0, dvRel = 0;
  long bitwise = 0;
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    const Record &p = a.particles[k], &q = b.particles[k];
    ASSERT_EQ(p.id, q.id);
    ASSERT_EQ(p.m, q.m) << "particle " << p.id << ": mass changed";  // every particle's mass exactly
    const double xn = std::hypot(p.x[0], p.x[1]);
    dxRel = std::max(dxRel, std::hypot(p.x[0] - q.x[0], p.x[1] - q.x[1]) / xn);
    dvRel = std::max(dvRel, std::hypot(p.v[0] - q.v[0], p.v[1] - q.v[1]) / speed);
    bitwise += p.x[0] == q.x[0] && p.x[1] == q.x[1] && p.v[0] == q.v[0] && p.v[1] == q.v[1];
  }
  std::printf("rebalance after step %d of %d: imbalance %.4f -> %.4f, moved %lld particles, %.2e s\n"
              "  vs the straight run: max rel |dx| %.2e, max |dv|/3 m/s %.2e, rel |dp| %.2e, "
              "%ld of %zu particles bit-identical\n",
              steps / 2, steps, b.report.imbalance_before, b.report.imbalance_after,
              static_cast<long long>(b.report.moved), b.report.seconds, dxRel, dvRel, dp / pScale, bitwise,
              a.particles.size());
  EXPECT_LE(dxRel, 1e-12);
  EXPECT_LE(dvRel, 1e-12);
}

TEST(PartitionBalance, SameSceneTwiceIsBitwise) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  ASSERT_EQ(sizeOf(comm), 2) << "run on 2 ranks";
  const Scene scene = sandPile("metis", "[0, -3]", 1.02);
  const int steps = 200;
  std::vector<std::vector<Record>> runs;
  std::vector<int> rebalances;
  for (int run = 0; run < 2; ++run) {
    Simulation<2> sim(comm, scene);
    for (int s = 0; s < steps; ++s) sim.step(sim.stableTimeStep());
    rebalances.push_back(sim.rebalances());
    runs.push_back(gatherById(sim, comm));
  }
  EXPECT_GT(rebalances[0], 1) << "no automatic rebalance: the test does not test the decision";
  EXPECT_EQ(rebalances[0], rebalances[1]);
  if (rankOf(comm) != 0) return;
  std::printf("two runs of %d steps: %d and %d repartitions (incl. the constructor's)\n", steps, rebalances[0],
              rebalances[1]);
  ASSERT_EQ(runs[0].size(), runs[1].size());
  long differ = 0;
  for (std::size_t k = 0; k < runs[0].size(); ++k) {
    const Record &p = runs[0][k], &q = runs[1][k];
    ASSERT_EQ(p.id, q.id);
    differ += p.x[0] != q.x[0] || p.x[1] != q.x[1] || p.v[0] != q.v[0] || p.v[1] != q.v[1] || p.m != q.m;
  }
  EXPECT_EQ(differ, 0) << "particles whose state differs between two identical runs";
}

}  // namespace
}  // namespace caldera
