// Checkpoint and restart of a sand scene (mechanics, gravity, plasticity: a block of sand thrown
// onto a sticky floor, so that the return mapping projects from the first steps). 20 steps straight
// against 10 steps + checkpoint + restore into a new Simulation + 10 steps, every step's dt from
// stableTimeStep(). The 1-rank runs are on rank 0's own communicator (MPI_Comm_split), the
// 2-rank runs on PETSC_COMM_WORLD; checkpoints go to a temporary directory made by rank 0.
// Checked:
//   - SameRankCountIsBitwise (1 rank, then 2 ranks): every dt of the restarted half equals the
//     straight run's bit for bit, and every field of every particle (id, material, mass, volume0,
//     position, velocity, F, C, stress, plastic_strain, return_case), sorted by id, is bitwise equal
//     after 20 steps; plastic projections did happen (plastic_strain > 0 somewhere).
//     On 2 ranks the restored Simulation keeps the partition the checkpoint stores (same rank
//     count, partitioner and block size), so the halo sums group by rank as in the straight run.
//   - MetisPartitionIsKept: the same with METIS's explicit block owners in the partition.
//   - ImplicitIsBitwiseAndRanksAgree: the same for the implicit integrator, on 1 and on 2 ranks,
//     in a scene whose fresh partition of the restored particles differs from the kept one (the
//     implicit solve's reductions are grouped by rank as well); 1 and 2 ranks agree to the Newton
//     tolerance.
//   - AcrossRankCounts: checkpoint on 2 ranks, restore on 1 (and checkpoint on 1, restore on 2):
//     after the 10 restarted steps dt agrees to 1e-12 relative, positions to 1e-12 relative,
//     velocities to 1e-12 of the speed scale, with the straight run on the checkpoint's rank count.
//   - DamagedOrForeignCheckpointIsRefused: a truncated checkpoint and one from another scene
//     make restore() throw InputError on every rank, and the Simulation is left as it was.
#include "../support/comm.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace caldera {
using testing::rankOf;
using testing::sizeOf;
namespace {
namespace fs = std::filesystem;

std::string sandText(const std::string& partitioner, int seed = 1) {
  return "dimension: 2\n"
         "domain: {lower: [0, 0], upper: [1, 0.5], dx: 0.005}\n"
         "kernel: quadratic\n"
         "time: {end: 1.0, frames: 10, cfl: 0.5, dt_max: 2.0e-4}\n"
         "effects: [mechanics, gravity, plasticity]\n"
         "seed: " + std::to_string(seed) + "\n"
         "materials:\n"
         "  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3, friction_angle_deg: 33}\n"
         "bodies:\n"
         "  - {shape: box, lower: [0.40, 0.011], upper: [0.60, 0.15], material: sand, particles_per_cell: 4, jitter: true, velocity: [0.5, -2.0]}\n"
         "boundaries:\n"
         "  default: {type: separating, friction: 0.5}\n"
         "  y_lower: {type: sticky}\n"
         "parallel: {partitioner: " + partitioner + ", rebalance_threshold: 1.0e9}\n"
         "output: {write: false}\n";
}

Scene sand(const std::string& partitioner = "sfc", int seed = 1) {
  return parseScene(sandText(partitioner, seed), "restart-sand");
}

// Heat only: a FLIP body at 600 K on a 300 K floor, BDF2 (nodal FLIP state, BDF2 history).
std::string heatOnlyText() {
  return "dimension: 2\n"
         "domain: {lower: [0, 0], upper: [1, 0.5], dx: 0.02}\n"
         "time: {end: 1.0, frames: 1, dt_max: 0.05}\n"
         "effects: [heat]\n"
         "materials:\n"
         "  - {name: rock, model: fixed_corotated, density: 2000, youngs_modulus: 1.0e6, poisson_ratio: 0.3, specific_heat: 800, conductivity: 400}\n"
         "bodies:\n"
         "  - {shape: box, lower: [0.2, 0.02], upper: [0.6, 0.3], material: rock, temperature: 600}\n"
         "boundaries:\n"
         "  y_lower: {temperature: 300}\n"
         "heat: {integrator: bdf2, transfer: flip, dt: 0.05}\n"
         "output: {write: false}\n";
}

Scene heatOnly() { return parseScene(heatOnlyText(), "restart-heat"); }

// Coupled: the sand scene hot on a cold floor, with plastic heating and BDF2.
Scene coupled() {
  std::string text = sandText("sfc");
  auto swap = [&](const std::string& a, const std::string& b) { text.replace(text.find(a), a.size(), b); };
  swap("effects: [mechanics, gravity, plasticity]", "effects: [mechanics, gravity, plasticity, heat, plastic_heating]");
  swap("friction_angle_deg: 33}", "friction_angle_deg: 33, specific_heat: 800, conductivity: 400, taylor_quinney: 0.9}");
  swap("velocity: [0.5, -2.0]}", "velocity: [0.5, -2.0], temperature: 600}");
  swap("  y_lower: {type: sticky}", "  y_lower: {type: sticky, temperature: 300}");
  // Heat every 3 mechanics steps: the checkpoint after step 10 falls one step into heat's lag.
  // A fixed operator: auto chooses by wall-clock time, which two separate runs need not share.
  text += "heat: {integrator: bdf2, transfer: blend, flip_blend: 0.9, every: 3, operator: assembled}\n";
  return parseScene(text, "restart-coupled");
}

// A directory every rank of PETSC_COMM_WORLD sees, made by rank 0 and removed by the destructor.
struct TempDir {
  std::string path;
  TempDir() {
    char buf[4096] = "";
    if (rankOf(PETSC_COMM_WORLD) == 0) {
      std::string tmpl = (fs::temp_directory_path() / "caldera-restart-XXXXXX").string();
      std::strncpy(buf, tmpl.c_str(), sizeof buf - 1);
      if (!mkdtemp(buf)) buf[0] = 0;
    }
    MPI_Bcast(buf, sizeof buf, MPI_CHAR, 0, PETSC_COMM_WORLD);
    MPI_Barrier(PETSC_COMM_WORLD);
    path = buf;
  }
  ~TempDir() {
    MPI_Barrier(PETSC_COMM_WORLD);
    if (rankOf(PETSC_COMM_WORLD) == 0 && !path.empty()) fs::remove_all(path);
  }
};

// Every field of every particle, one row per particle sorted by id, on rank 0 (collective).
struct State {
  std::vector<std::vector<double>> rows;
  std::vector<std::string> names;
  std::vector<int> offsets;  // first column of each field
};

template <int D>
State gather(const Simulation<D>& sim, MPI_Comm comm) {
  const auto& P = sim.particles();
  State s;
  int width = 0;
  for (const auto& f : P.fields()) {
    s.names.push_back(f.name);
    s.offsets.push_back(width);
    width += f.components;
  }
  std::vector<double> mine;
  mine.reserve(P.size() * width);
  for (std::size_t p = 0; p < P.size(); ++p)
    for (const auto& f : P.fields())
      for (int c = 0; c < f.components; ++c) mine.push_back(f.number(p * f.components + c));
  const int size = sizeOf(comm);
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<double> all;
  if (rankOf(comm) == 0) {
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    all.resize(displs[size - 1] + counts[size - 1]);
  }
  MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, comm);
  for (std::size_t k = 0; k + width <= all.size(); k += width)
    s.rows.emplace_back(all.begin() + k, all.begin() + k + width);
  const int idCol = s.offsets[P.id];
  std::sort(s.rows.begin(), s.rows.end(), [&](const auto& a, const auto& b) { return a[idCol] < b[idCol]; });
  return s;
}

struct Result {
  State state;
  std::vector<double> dts;
  double maxPlasticStrain = 0;
  double plasticHeat = 0;
};

template <int D>
void finish(Simulation<D>& sim, MPI_Comm comm, Result& r) {
  r.state = gather(sim, comm);
  r.plasticHeat = sim.plasticHeat();
  const FieldId eps = sim.particles().find("plastic_strain");
  double local = 0;
  for (std::size_t p = 0; eps >= 0 && p < sim.particles().size(); ++p)
    local = std::max(local, sim.particles().data(eps)[p]);
  MPI_Allreduce(&local, &r.maxPlasticStrain, 1, MPI_DOUBLE, MPI_MAX, comm);
}

// 20 steps straight.
Result straight(MPI_Comm comm, const Scene& scene) {
  Simulation<2> sim(comm, scene);
  Result r;
  for (int s = 0; s < 20; ++s) {
    r.dts.push_back(sim.stableTimeStep());
    sim.step(r.dts.back());
  }
  finish(sim, comm, r);
  return r;
}

// The first 10 steps, then a checkpoint to `path`. Collective over comm.
void firstHalf(MPI_Comm comm, const Scene& scene, const std::string& path) {
  Simulation<2> sim(comm, scene);
  for (int s = 0; s < 10; ++s) sim.step(sim.stableTimeStep());
  sim.checkpoint(path);
}

// A new Simulation built from the checkpoint at `path`, then 10 steps. Collective over comm.
Result secondHalf(MPI_Comm comm, const Scene& scene, const std::string& path) {
  Simulation<2> sim(comm, scene, path);
  EXPECT_EQ(sim.steps(), 10);
  Result r;
  for (int s = 0; s < 10; ++s) {
    r.dts.push_back(sim.stableTimeStep());
    sim.step(r.dts.back());
  }
  EXPECT_EQ(sim.steps(), 20);
  finish(sim, comm, r);
  return r;
}

// Rank 0 of the comparison: the differences of the last state; bitwise = every bit of every field.
struct Difference {
  bool bitwise = true;
  double dx = 0, dv = 0, ddt = 0;  // max relative position, velocity / speed scale, dt
  double dT = 0;                   // max relative temperature (scenes with heat)
  double abs = 0;                  // max absolute difference of any field's value
  std::string absField;            // the field it is in
  std::string firstMismatch;
};

Difference compare(const Result& a, const Result& b, const std::vector<double>& dtsA) {
  Difference d;
  EXPECT_EQ(a.state.rows.size(), b.state.rows.size());
  EXPECT_EQ(a.state.names, b.state.names);
  if (a.state.rows.size() != b.state.rows.size() || a.state.names != b.state.names) {
    d.bitwise = false;
    return d;
  }
  const auto col = [&](const char* name) {
    for (std::size_t f = 0; f < a.state.names.size(); ++f)
      if (a.state.names[f] == name) return a.state.offsets[f];
    ADD_FAILURE() << name;
    return 0;
  };
  const int x = col("position"), v = col("velocity");
  int T = -1;
  for (std::size_t f = 0; f < a.state.names.size(); ++f)
    if (a.state.names[f] == "temperature") T = a.state.offsets[f];
  const double speed = 2.0;
  for (std::size_t k = 0; k < a.state.rows.size(); ++k) {
    const auto &p = a.state.rows[k], &q = b.state.rows[k];
    if (std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) != 0 && d.bitwise) {
      d.bitwise = false;
      for (std::size_t c = 0; c < p.size(); ++c)
        if (std::memcmp(&p[c], &q[c], sizeof(double)) != 0) {
          std::size_t f = 0;
          while (f + 1 < a.state.offsets.size() && a.state.offsets[f + 1] <= static_cast<int>(c)) ++f;
          char buf[200];
          std::snprintf(buf, sizeof buf, "particle row %zu, field %s: %.17g vs %.17g", k, a.state.names[f].c_str(),
                        p[c], q[c]);
          d.firstMismatch = buf;
          break;
        }
    }
    for (std::size_t c = 0; c < p.size(); ++c)
      if (std::abs(p[c] - q[c]) > d.abs) {
        d.abs = std::abs(p[c] - q[c]);
        std::size_t f = 0;
        while (f + 1 < a.state.offsets.size() && a.state.offsets[f + 1] <= static_cast<int>(c)) ++f;
        d.absField = a.state.names[f];
      }
    d.dx = std::max(d.dx, std::hypot(p[x] - q[x], p[x + 1] - q[x + 1]) / std::hypot(p[x], p[x + 1]));
    d.dv = std::max(d.dv, std::hypot(p[v] - q[v], p[v + 1] - q[v + 1]) / speed);
    if (T >= 0) d.dT = std::max(d.dT, std::abs(p[T] - q[T]) / std::abs(p[T]));
  }
  if (std::memcmp(&a.plasticHeat, &b.plasticHeat, sizeof(double)) != 0) {
    d.bitwise = false;
    d.firstMismatch += " plastic heat " + std::to_string(a.plasticHeat) + " vs " + std::to_string(b.plasticHeat);
  }
  // b's dts against the last of a's (a restarted half's against the straight run's second half)
  const std::size_t offset = dtsA.size() - b.dts.size();
  for (std::size_t s = 0; s < b.dts.size(); ++s) {
    const double ref = dtsA[offset + s];
    if (std::memcmp(&ref, &b.dts[s], sizeof(double)) != 0) d.bitwise = false;
    d.ddt = std::max(d.ddt, std::abs(ref - b.dts[s]) / ref);
  }
  return d;
}

void report(const char* what, const Difference& d) {
  std::printf("%-44s bitwise %-3s  max rel dx %.2e  max dv/2 m/s %.2e  max rel ddt %.2e  max rel dT %.2e  "
              "max abs %.2e (%s)  %s\n",
              what, d.bitwise ? "yes" : "no", d.dx, d.dv, d.ddt, d.dT, d.abs, d.absField.c_str(),
              d.firstMismatch.c_str());
}

TEST(Restart, SameRankCountIsBitwise) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const Scene scene = sand("sfc");
  const int rank = rankOf(PETSC_COMM_WORLD);

  // 1 rank, on rank 0's own communicator.
  MPI_Comm self;
  MPI_Comm_split(PETSC_COMM_WORLD, rank, 0, &self);
  if (rank == 0) {
    const Result ref = straight(self, scene);
    firstHalf(self, scene, dir.path + "/one.h5");
    const Result restarted = secondHalf(self, scene, dir.path + "/one.h5");
    const Difference d = compare(ref, restarted, ref.dts);
    report("1 rank: straight vs restarted", d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
    EXPECT_GT(ref.maxPlasticStrain, 0) << "no plastic flow: the scene does not exercise the plastic state";
    std::printf("  %zu particles, max plastic strain %.3e\n", ref.state.rows.size(), ref.maxPlasticStrain);
  }
  MPI_Barrier(PETSC_COMM_WORLD);
  MPI_Comm_free(&self);

  // 2 ranks.
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Result ref = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/two.h5");
  const Result restarted = secondHalf(comm, scene, dir.path + "/two.h5");
  if (rank == 0) {
    const Difference d = compare(ref, restarted, ref.dts);
    report("2 ranks: straight vs restarted", d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
    EXPECT_GT(ref.maxPlasticStrain, 0);
  }
}

// With METIS the kept partition holds METIS's explicit owners of blocks (stored in the checkpoint)
// and the restart continues bitwise. (In this scene a fresh METIS partition of the restored
// particles happens to be the same; the implicit test below has a scene where it is not.)
TEST(Restart, MetisPartitionIsKept) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const Scene scene = sand("metis");
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Result plain = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/metis.h5");
  const Result restarted = secondHalf(comm, scene, dir.path + "/metis.h5");
  std::size_t assigned;
  {
    Simulation<2> restored(comm, scene, dir.path + "/metis.h5");
    assigned = restored.partition().assigned().size();
  }
  if (rankOf(comm) == 0) {
    const Difference d = compare(plain, restarted, plain.dts);
    report("2 ranks, metis: straight vs restarted", d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
    EXPECT_GT(assigned, 0u) << "METIS assigned no block: the test does not exercise the explicit owners";
  }
}

// G2P's FLIP part keeps no state beyond the particles' v and C (the grid's v^n is rebuilt every step).
TEST(Restart, FlipBlendIsBitwise) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const Scene scene = parseScene("flip_blend: 0.99\n" + sandText("sfc", 1), "restart-sand-flip");
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Result plain = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/flip.h5");
  const Result restarted = secondHalf(comm, scene, dir.path + "/flip.h5");
  if (rankOf(comm) == 0) {
    const Difference d = compare(plain, restarted, plain.dts);
    report("2 ranks, flip_blend 0.99: straight vs restarted", d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
  }
}

// The volume correction's dilation is particle state: a restart continues it bitwise, and at the
// checkpoint the thrown block's splash has stored some (so a restart that lost it would differ).
TEST(Restart, VolumeCorrectionIsBitwise) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  std::string text = sandText("sfc", 1);
  const std::string angle = "friction_angle_deg: 33}";
  text.replace(text.find(angle), angle.size(), "friction_angle_deg: 33, volume_correction: true}");
  const Scene scene = parseScene(text, "restart-sand-volume-correction");
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Result plain = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/vc.h5");
  const Result restarted = secondHalf(comm, scene, dir.path + "/vc.h5");
  Simulation<2> atCheckpoint(comm, scene, dir.path + "/vc.h5");
  const FieldId dilation = atCheckpoint.particles().find("dilation");
  ASSERT_GE(dilation, 0);
  double local = 0, stored = 0;
  for (std::size_t p = 0; p < atCheckpoint.particles().size(); ++p)
    local = std::max(local, atCheckpoint.particles().data(dilation)[p]);
  MPI_Allreduce(&local, &stored, 1, MPI_DOUBLE, MPI_MAX, comm);
  if (rankOf(comm) == 0) {
    const Difference d = compare(plain, restarted, plain.dts);
    report("2 ranks, volume correction: straight vs restarted", d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
    std::printf("largest dilation at the checkpoint: %.3g\n", stored);
    EXPECT_GT(stored, 1e-4);
  }
}

// The implicit integrator (sand thrown onto a sticky floor, 20 steps at dt_max 2e-3, 10x the
// explicit scene's): a restart on the same rank count continues the run bit for bit, on 1 rank and
// on 2 (docs/implicit.md). On 2 ranks the restored particles, partitioned afresh, would go to other
// ranks than the run's partition has them (the block was thrown 10x farther than in the explicit
// scene): checked, so that the restart needs the kept partition to be bitwise (restarted on a fresh
// partition it differed from the first restarted step on: after 10 steps 2.2e-16 m in x, 4.5e-15 m/s
// in v, 4.2e-15 in F, 3.1e-11 Pa in stress). 1 and 2 ranks agree to the Newton tolerance (their
// sums differ in order).
TEST(Restart, ImplicitIsBitwiseAndRanksAgree) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  std::string text = sandText("sfc", 1);
  const std::string time = "time: {end: 1.0, frames: 10, cfl: 0.5, dt_max: 2.0e-4}";
  text.replace(text.find(time), time.size(), "time: {end: 1.0, frames: 10, cfl: 0.5, dt_max: 2.0e-3, integrator: implicit}");
  const Scene scene = parseScene(text, "restart-sand-implicit");
  const int rank = rankOf(PETSC_COMM_WORLD);
  const auto expectBitwise = [](const Difference& d) {
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
    EXPECT_EQ(d.abs, 0.0) << d.absField;  // every field: x, v, F, C, stress, plastic state
    EXPECT_EQ(d.ddt, 0.0);
  };

  // 1 rank, on rank 0's own communicator.
  MPI_Comm self;
  MPI_Comm_split(PETSC_COMM_WORLD, rank, 0, &self);
  Result one;
  if (rank == 0) {
    one = straight(self, scene);
    firstHalf(self, scene, dir.path + "/implicit1.h5");
    const Result restarted = secondHalf(self, scene, dir.path + "/implicit1.h5");
    const Difference d = compare(one, restarted, one.dts);
    report("1 rank, implicit: straight vs restarted", d);
    expectBitwise(d);
    EXPECT_GT(one.maxPlasticStrain, 0) << "no plastic flow: the scene does not exercise the plastic state";
  }
  MPI_Barrier(PETSC_COMM_WORLD);
  MPI_Comm_free(&self);

  // 2 ranks.
  MPI_Comm comm = PETSC_COMM_WORLD;
  const Result plain = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/implicit2.h5");
  const Result restarted = secondHalf(comm, scene, dir.path + "/implicit2.h5");
  long moved;
  {
    Simulation<2> fresh(comm, scene, dir.path + "/implicit2.h5");
    moved = fresh.rebalance().moved;  // what partitioning the restored particles afresh would move
  }
  if (rank == 0) {
    const Difference d = compare(plain, restarted, plain.dts);
    report("2 ranks, implicit: straight vs restarted", d);
    expectBitwise(d);
    std::printf("  a fresh partition of the restored particles would move %ld of them\n", moved);
    EXPECT_GT(moved, 0) << "the scene no longer tells a kept partition from a fresh one";
    EXPECT_GT(plain.maxPlasticStrain, 0) << "no plastic flow: the scene does not exercise the plastic state";
    const Difference r = compare(one, plain, one.dts);
    report("implicit: 1 rank vs 2 ranks", r);
    EXPECT_LE(r.dx, 1e-6);
    EXPECT_LE(r.dv, 1e-4);
  }
}

TEST(Restart, AcrossRankCounts) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const Scene scene = sand("sfc");
  const int rank = rankOf(PETSC_COMM_WORLD);
  MPI_Comm comm = PETSC_COMM_WORLD, self;
  MPI_Comm_split(PETSC_COMM_WORLD, rank, 0, &self);

  // checkpoint on 2 ranks, restore on 1
  const Result ref2 = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/from2.h5");
  if (rank == 0) {
    const Result on1 = secondHalf(self, scene, dir.path + "/from2.h5");
    const Difference d = compare(ref2, on1, ref2.dts);
    report("checkpoint on 2 ranks, restore on 1", d);
    EXPECT_LE(d.dx, 1e-12);
    EXPECT_LE(d.dv, 1e-12);
    EXPECT_LE(d.ddt, 1e-12);
  }
  MPI_Barrier(comm);

  // checkpoint on 1 rank, restore on 2
  Result ref1;
  if (rank == 0) {
    ref1 = straight(self, scene);
    firstHalf(self, scene, dir.path + "/from1.h5");
  }
  MPI_Barrier(comm);
  const Result on2 = secondHalf(comm, scene, dir.path + "/from1.h5");
  if (rank == 0) {
    const Difference d = compare(ref1, on2, ref1.dts);
    report("checkpoint on 1 rank, restore on 2", d);
    EXPECT_LE(d.dx, 1e-12);
    EXPECT_LE(d.dv, 1e-12);
    EXPECT_LE(d.ddt, 1e-12);
  }
  MPI_Barrier(comm);
  MPI_Comm_free(&self);
}

// A Simulation built from a checkpoint does not seed and partition a fresh run first: the particles
// move to their owners once. Checkpointed at step 0, the restored run starts from the same id
// blocks as seeding, so it migrates exactly as many particles as the fresh run did (twice as
// many when it seeded and distributed before reading the checkpoint).
TEST(Restart, RestoringMovesTheParticlesOnce) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const Scene scene = sand("sfc");
  Simulation<2> fresh(PETSC_COMM_WORLD, scene);
  fresh.checkpoint(dir.path + "/zero.h5");
  long moved[2] = {static_cast<long>(fresh.particlesMigrated()), 0}, total[2];
  Simulation<2> restored(PETSC_COMM_WORLD, scene, dir.path + "/zero.h5");
  moved[1] = static_cast<long>(restored.particlesMigrated());
  MPI_Allreduce(moved, total, 2, MPI_LONG, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_GT(total[0], 0) << "the scene must cross the partition";
  EXPECT_EQ(total[1], total[0]);
  EXPECT_EQ(restored.totals().particles, fresh.totals().particles);
}

TEST(Restart, DamagedOrForeignCheckpointIsRefused) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  MPI_Comm comm = PETSC_COMM_WORLD;
  const int rank = rankOf(comm);
  const std::string good = dir.path + "/good.h5", cut = dir.path + "/truncated.h5",
                    foreign = dir.path + "/foreign.h5";
  firstHalf(comm, sand("sfc"), good);
  firstHalf(comm, sand("sfc", 2), foreign);  // another scene: a different seed, same fields
  if (rank == 0) {
    fs::copy_file(good, cut);
    fs::resize_file(cut, fs::file_size(good) / 2);
  }
  MPI_Barrier(comm);

  Simulation<2> sim(comm, sand("sfc"));
  sim.step(sim.stableTimeStep());
  const Totals before = sim.totals();
  for (const std::string& path : {cut, foreign}) {
    bool refused = false;
    try {
      sim.restore(path);
    } catch (const InputError& e) {
      refused = true;
      if (rank == 0) std::printf("refused %s: %s\n", fs::path(path).filename().c_str(), e.what());
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": not an InputError: " << e.what();
    }
    EXPECT_TRUE(refused) << path << " was accepted";
    MPI_Barrier(comm);
  }
  // Refusing left the Simulation as it was: it still steps and holds the same particles.
  EXPECT_EQ(sim.steps(), 1);
  const Totals after = sim.totals();
  EXPECT_EQ(after.particles, before.particles);
  EXPECT_EQ(after.mass, before.mass);
  EXPECT_EQ(after.momentum, before.momentum);
  sim.step(sim.stableTimeStep());
  // and the good one is accepted
  EXPECT_NO_THROW(sim.restore(good));
  EXPECT_EQ(sim.steps(), 10);
}

// Heat: the same bitwise and across-rank-count checks for a heat-only and a coupled scene. Every
// piece of heat state that outlives a step is in the checkpoint: FLIP's nodal state, BDF2's
// history and dt, the plastic-heat total (before, the heat-only scene ended up to ~50 K away).
void heatRestart(const Scene& scene, const char* name) {
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const int rank = rankOf(PETSC_COMM_WORLD);
  MPI_Comm comm = PETSC_COMM_WORLD, self;
  MPI_Comm_split(PETSC_COMM_WORLD, rank, 0, &self);
  Result ref1;
  if (rank == 0) {
    ref1 = straight(self, scene);
    firstHalf(self, scene, dir.path + "/one.h5");
    const Result restarted = secondHalf(self, scene, dir.path + "/one.h5");
    const Difference d = compare(ref1, restarted, ref1.dts);
    report((std::string(name) + ", 1 rank: straight vs restarted").c_str(), d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
  }
  MPI_Barrier(comm);
  const Result ref2 = straight(comm, scene);
  firstHalf(comm, scene, dir.path + "/two.h5");
  const Result restarted2 = secondHalf(comm, scene, dir.path + "/two.h5");
  const Result from1 = secondHalf(comm, scene, dir.path + "/one.h5");
  if (rank == 0) {
    const Difference d = compare(ref2, restarted2, ref2.dts);
    report((std::string(name) + ", 2 ranks: straight vs restarted").c_str(), d);
    EXPECT_TRUE(d.bitwise) << d.firstMismatch;
    const Difference e = compare(ref1, from1, ref1.dts);
    report((std::string(name) + ", checkpoint on 1 rank, restore on 2").c_str(), e);
    EXPECT_LE(e.dT, 1e-12);
    EXPECT_LE(e.dx, 1e-12);
    EXPECT_LE(e.dv, 1e-12);
    EXPECT_LE(std::abs(from1.plasticHeat - ref1.plasticHeat), 1e-12 * std::abs(ref1.plasticHeat));
  }
  MPI_Barrier(comm);
  MPI_Comm_free(&self);
}

TEST(Restart, HeatOnlyIsAContinuation) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  heatRestart(heatOnly(), "heat only");
}

// kappa(theta) and c(theta): the operator is rebuilt every step from theta_p, the nodal FLIP state
// stays (backward Euler: bdf2 does not take a c table).
TEST(Restart, HeatTablesAreAContinuation) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  Scene s = heatOnly();
  s.heat.integrator = HeatIntegrator::BackwardEuler;
  s.materials[0].tables["conductivity"] = {{300, 600}, {100.0, 400.0}};
  s.materials[0].tables["specific_heat"] = {{300, 450, 600}, {600.0, 1000.0, 800.0}};
  heatRestart(s, "heat tables");
}

// Phase change acts on theta_p after each heat solve, so the checkpoint's nodal FLIP state folds in
// a non-zero P2G of what it did, with linear heat on the quadratic grid's blocks (the heat stencil's
// base node may sit in the next block).
TEST(Restart, HeatPhaseChangeIsAContinuation) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  std::string text = heatOnlyText();
  auto swap = [&](const std::string& a, const std::string& b) { text.replace(text.find(a), a.size(), b); };
  swap("effects: [heat]", "effects: [heat, phase_change]");
  swap("conductivity: 400}", "conductivity: 400, melting_temperature: 560, latent_heat: 2.0e4}");
  const Scene s = parseScene(text, "restart-heat-phase");
  ASSERT_EQ(s.kernel, KernelOrder::Quadratic);
  ASSERT_EQ(s.heat.kernel, KernelOrder::Linear);
  heatRestart(s, "heat with phase change");
}

TEST(Restart, CoupledHeatIsAContinuation) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  heatRestart(coupled(), "coupled");
}

// heat.operator = auto: the running measurement that picks each solve's operator is in the
// checkpoint, so a restarted run decides from it instead of probing again. (Its choices follow
// wall-clock time, so the runs themselves need not be bitwise.)
TEST(Restart, AutoOperatorMeasurementIsCheckpointed) {
  ASSERT_EQ(sizeOf(PETSC_COMM_WORLD), 2) << "run on 2 ranks";
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  std::string text = sandText("sfc");
  auto swap = [&](const std::string& a, const std::string& b) { text.replace(text.find(a), a.size(), b); };
  swap("effects: [mechanics, gravity, plasticity]", "effects: [mechanics, gravity, plasticity, heat]");
  swap("friction_angle_deg: 33}", "friction_angle_deg: 33, specific_heat: 800, conductivity: 400}");
  swap("velocity: [0.5, -2.0]}", "velocity: [0.5, -2.0], temperature: 600}");
  swap("  y_lower: {type: sticky}", "  y_lower: {type: sticky, temperature: 300}");
  text += "heat: {every: 2, operator: auto}\n";
  const Scene scene = parseScene(text, "restart-auto");
  const auto measured = [](const std::string& summary) {
    const std::size_t a = summary.find("(last measured"), b = summary.find("; solves");
    return a == std::string::npos || b == std::string::npos ? std::string() : summary.substr(a, b - a);
  };
  std::string before;
  {
    Simulation<2> sim(PETSC_COMM_WORLD, scene);
    for (int s = 0; s < 10; ++s) sim.step(sim.stableTimeStep());
    sim.checkpoint(dir.path + "/auto.h5");
    before = measured(sim.summary());
  }
  Simulation<2> restored(PETSC_COMM_WORLD, scene, dir.path + "/auto.h5");
  if (rankOf(PETSC_COMM_WORLD) == 0) std::printf("measured at the checkpoint: %s\n", before.c_str());
  EXPECT_FALSE(before.empty()) << "5 solves measured both operators";
  EXPECT_EQ(measured(restored.summary()), before);
}

}  // namespace
}  // namespace caldera
