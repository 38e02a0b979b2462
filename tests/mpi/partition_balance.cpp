// METIS rebalancing on 2 ranks, on the shipped sand pile (configs/scenes/sand-pile-2d.yaml; the
// test replaces its `parallel` and `output` lines: rebalance_threshold 1e9 so that only explicit
// rebalance() calls repartition, and no output). Checked:
//   - SandPileIsBalancedAndCutsLessThanTheCurve: the sand is thrown down at 2 m/s, lands at
//     ~0.05 s and spreads; at 0.08 s (~600 steps at the CFL dt) rebalance() with METIS gives
//     imbalance_after <= 1.05 (max/mean block weight); the edge cut of METIS and of the
//     space-filling-curve split of the same blocks are printed and METIS <= 1.05 x SFC; the ids
//     are exactly 0..N-1 after it; total mass unchanged to 1e-12 (a plain sum in another order); the report's edge cut equals
//     partitionQuality() of an independent metisPartition() of the same blocks.
//   - RebalanceInTheMiddleChangesNothingPhysical: the sand thrown down at 3 m/s (so that blocks are
//     vacated and new ones activated), 200 steps straight against 200 steps with rebalance() after
//     step 100 (moved > 0, so the partition really changed), on the same dt sequence. After
//     each: ids exactly 0..N-1; at the end every particle's mass equal exactly (the total to 1e-12:
//     totals() is a plain sum, taken in another order), momentum to 1e-12 relative,
//     positions to 1e-12 relative and velocities to 1e-12 of the speed scale, after sorting by id.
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
namespace {

int rankOf(MPI_Comm comm) {
  int r;
  MPI_Comm_rank(comm, &r);
  return r;
}
int sizeOf(MPI_Comm comm) {
  int s;
  MPI_Comm_size(comm, &s);
  return s;
}

// The shipped sand pile with the test's parallel/output settings; `bodyVelocity` (YAML vector or
// empty) is inserted into the body.
Scene sandPile(const std::string& partitioner, const std::string& bodyVelocity = "") {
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
  os << "parallel: {partitioner: " << partitioner << ", rebalance_threshold: 1.0e9}\n"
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
  const double* id = P.data(P.id);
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

// The (block, particle count) list the Simulation partitions: blocks of the particles' base nodes.
std::vector<std::pair<BlockKey, double>> blockWeights(Simulation<2>& sim, MPI_Comm comm) {
  const int width = static_cast<int>(sim.scene().kernel) + 1;
  const auto& P = sim.particles();
  const Vec<2>* x = P.as<Vec<2>>(P.x);
  std::unordered_map<BlockKey, double> w;
  for (std::size_t p = 0; p < P.size(); ++p) w[sim.grid().blockOf(sim.grid().baseNode(x[p], width))] += 1;
  return Partition::gather(comm, {w.begin(), w.end()});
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

  const auto blocks = blockWeights(sim, comm);
  const RebalanceReport r = sim.rebalance();
  const int face = sim.grid().nodesPerBlock() / sim.grid().lattice().B;
  const Partition sfc = Partition::spaceFillingCurve(blocks, 2);
  const PartitionQuality qs = partitionQuality<2>(blocks, sfc, 2, face);
  const Partition metis = metisPartition<2>(comm, blocks, 2, sfc, face);
  const PartitionQuality qm = partitionQuality<2>(blocks, metis, 2, face);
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

}  // namespace
}  // namespace caldera
