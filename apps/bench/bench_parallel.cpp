// Parallel costs of a 3D sand scene (a block of sand thrown onto a sticky floor; mechanics, gravity,
// plasticity): partition (the distributed curve split and METIS on rank 0: time and bytes held
// per rank) and migration per rebalance, the halo per rank, checkpoint write/read bandwidth, and
// the step timing for strong scaling. Run it on 1, 2, 4, ... ranks and compare (docs/scaling.md):
//   mpirun -n 1 build/apps/bench_parallel
//   mpirun -n 2 build/apps/bench_parallel
// Options: -dx <m> (0.01: 64000 particles), -steps <n> (30), -dir <path> (checkpoint directory,
// default the system temp dir), -block_size <B> (4), -partitioner <sfc|metis> (sfc).
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"
#include "parallel/metis_partition.hpp"
#include "parallel/partition.hpp"
#include "sim/simulation.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <unordered_map>

using namespace caldera;
namespace fs = std::filesystem;

namespace {

std::string sceneText(double dx, int B, const std::string& partitioner) {
  std::ostringstream os;
  os.precision(17);
  os << "dimension: 3\n"
     << "domain: {lower: [0, 0, 0], upper: [0.64, 0.32, 0.64], dx: " << dx << ", block_size: " << B << "}\n"
     << "kernel: quadratic\n"
     << "time: {end: 1.0, frames: 10, cfl: 0.5, dt_max: 2.0e-4}\n"
     << "effects: [mechanics, gravity, plasticity]\n"
     << "materials:\n"
     << "  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3, "
        "friction_angle_deg: 33}\n"
     << "bodies:\n"
     << "  - {shape: box, lower: [0.22, 0.021, 0.22], upper: [0.42, 0.221, 0.42], material: sand, "
        "particles_per_cell: 8, velocity: [0, -1.0, 0]}\n"
     << "boundaries:\n"
     << "  default: {type: separating, friction: 0.5}\n"
     << "  y_lower: {type: sticky}\n"
     << "parallel: {partitioner: " << partitioner << ", rebalance_threshold: 1.0e9}\n"
     << "output: {write: false}\n";
  return os.str();
}

double maxOver(MPI_Comm comm, double v) {
  double m;
  CALDERA_MPI(MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_MAX, comm));
  return m;
}
double sumOver(MPI_Comm comm, double v) {
  double m;
  CALDERA_MPI(MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_SUM, comm));
  return m;
}

int bench(MPI_Comm comm) {
  int rank, size;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  PetscReal dx = 0.01;
  PetscInt steps = 30, B = 4;
  char dirBuf[PETSC_MAX_PATH_LEN] = "";
  PetscBool haveDir = PETSC_FALSE;
  CALDERA_PETSC(PetscOptionsGetReal(nullptr, nullptr, "-dx", &dx, nullptr));
  CALDERA_PETSC(PetscOptionsGetInt(nullptr, nullptr, "-steps", &steps, nullptr));
  CALDERA_PETSC(PetscOptionsGetInt(nullptr, nullptr, "-block_size", &B, nullptr));
  CALDERA_PETSC(PetscOptionsGetString(nullptr, nullptr, "-dir", dirBuf, sizeof dirBuf, &haveDir));
  char partitionerBuf[16] = "sfc";
  CALDERA_PETSC(PetscOptionsGetString(nullptr, nullptr, "-partitioner", partitionerBuf, sizeof partitionerBuf, nullptr));
  const std::string partitioner = partitionerBuf;
  if (std::count(partitionerNames().begin(), partitionerNames().end(), partitioner) == 0) {
    if (rank == 0) std::fprintf(stderr, "bench_parallel: -partitioner %s (allowed: sfc, metis)\n", partitionerBuf);
    return 2;
  }
  const std::string dir = haveDir ? std::string(dirBuf) : fs::temp_directory_path().string();
  const Scene scene = parseScene(sceneText(dx, static_cast<int>(B), partitioner), "bench-parallel-3d");
  auto say = [&](const char* fmt, auto... args) {
    if (rank == 0) std::printf(fmt, args...);
  };

  CALDERA_MPI(MPI_Barrier(comm));
  double t0 = MPI_Wtime();
  Simulation<3> sim(comm, scene);
  const double setup = maxOver(comm, MPI_Wtime() - t0);
  const Index particles = sim.totals().particles;
  say("bench_parallel: 3D sand, %lld particles, dx %g, B %d, %d rank(s), %s; setup %.3f s\n",
      static_cast<long long>(particles), dx, static_cast<int>(B), size, partitioner.c_str(), setup);
  const RebalanceReport first = sim.lastRebalance();
  say("initial repartition (in the constructor): imbalance %.4f -> %.4f, edge cut %.0f, "
      "moved %lld particles, %.4f s\n",
      first.imbalance_before, first.imbalance_after, first.edge_cut, static_cast<long long>(first.moved),
      first.seconds);

  // Warm-up, then the timed steps.
  for (int s = 0; s < 2; ++s) sim.step(sim.stableTimeStep());
  CALDERA_MPI(MPI_Barrier(comm));
  t0 = MPI_Wtime();
  for (PetscInt s = 0; s < steps; ++s) sim.step(sim.stableTimeStep());
  CALDERA_MPI(MPI_Barrier(comm));
  const double stepSeconds = (MPI_Wtime() - t0) / static_cast<double>(steps);
  say("steps: %d timed, %.4f s/step, %.4g particle-steps/s (%d rank(s)); projected %lld of %lld\n",
      static_cast<int>(steps), stepSeconds, particles / stepSeconds, size,
      static_cast<long long>(sim.plasticity().projected + sim.plasticity().tip), static_cast<long long>(particles));

  // Halo of the current partition.
  const auto& g = sim.grid();
  const double owned = sumOver(comm, static_cast<double>(g.ownedNodes()));
  const double ghosts = sumOver(comm, static_cast<double>(g.ghostNodes()));
  const double maxGhosts = maxOver(comm, static_cast<double>(g.ghostNodes()));
  const double maxOwned = maxOver(comm, static_cast<double>(g.ownedNodes()));
  const double neighbours = maxOver(comm, g.haloNeighbours());
  const double blocksTotal = sumOver(comm, g.ownedBlocks());
  say("halo: %.0f owned nodes (%.0f blocks of %d), %.0f ghost nodes in all; per rank max %.0f owned, %.0f ghosts, "
      "%.0f neighbour rank(s); ghost/owned %.3f; %.0f bytes per rank per step (sum + copy back of %d doubles)\n",
      owned, blocksTotal, g.nodesPerBlock(), ghosts, maxOwned, maxGhosts, neighbours, owned > 0 ? ghosts / owned : 0,
      2.0 * 4 * 8 * maxGhosts, 4);

  // Partition cost on the current blocks: time (max over ranks, median of 5) and the bytes rank 0
  // holds for it: the Partition itself, and while partitioning the bisection's 4 arrays of P-1
  // (curve) or the gathered block list, 16 bytes per block on every rank (METIS).
  const int width = static_cast<int>(scene.kernel) + 1;
  const caldera::Vec<3>* x = sim.particles().as<caldera::Vec<3>>(sim.particles().x);
  std::unordered_map<BlockKey, double> w;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) w[g.blockOf(g.baseNode(x[p], width))] += 1;
  const std::vector<std::pair<BlockKey, double>> local(w.begin(), w.end());
  const int face = g.nodesPerBlock() / g.lattice().B;
  const int reps = 5;
  auto median = [&](auto&& f) {
    std::vector<double> t(reps);
    for (double& s : t) {
      CALDERA_MPI(MPI_Barrier(comm));
      const double start = MPI_Wtime();
      f();
      s = maxOver(comm, MPI_Wtime() - start);
    }
    std::sort(t.begin(), t.end());
    return t[reps / 2];
  };
  Partition sfc, metis;
  std::size_t gathered = 0;
  const double sfcSeconds = median([&] { sfc = Partition::spaceFillingCurve(comm, local); });
  const double metisSeconds = median([&] {
    const auto blocks = Partition::gather(comm, local);
    gathered = blocks.size() * (sizeof(BlockKey) + sizeof(double));
    metis = sfc;
    metis.assign(metisOwners<3>(comm, blocks, sfc, face));
  });
  const PartitionQuality qs = partitionQuality<3>(comm, local, sfc, face);
  const PartitionQuality qm = partitionQuality<3>(comm, local, metis, face);
  const std::size_t bisection = 4 * sizeof(double) * static_cast<std::size_t>(size - 1);
  say("partition of %lld blocks on %d rank(s): SFC (distributed) %.2e s, imbalance %.4f, edge cut %.0f, "
      "bytes on rank 0 %zu (+%zu while partitioning); METIS (gather, rank 0, broadcast) %.2e s, imbalance %.4f, "
      "edge cut %.0f, bytes on rank 0 %zu (+%zu gathered list)\n",
      static_cast<long long>(qs.blocks), size, sfcSeconds, qs.imbalance, qs.edge_cut, sfc.bytes(), bisection,
      metisSeconds, qm.imbalance, qm.edge_cut, metis.bytes(), gathered);
  const RebalanceReport r = sim.rebalance();
  say("rebalance() after %ld steps: imbalance %.4f -> %.4f, edge cut %.0f, moved %lld particles, %.4f s\n",
      sim.steps(), r.imbalance_before, r.imbalance_after, r.edge_cut, static_cast<long long>(r.moved), r.seconds);

  // Checkpoint bandwidth.
  char name[64];
  std::snprintf(name, sizeof name, "/bench_parallel_np%d.h5", size);
  const std::string path = dir + name;
  CALDERA_MPI(MPI_Barrier(comm));
  t0 = MPI_Wtime();
  sim.checkpoint(path);
  CALDERA_MPI(MPI_Barrier(comm));
  const double writeSeconds = MPI_Wtime() - t0;
  double bytes = 0;
  if (rank == 0) bytes = static_cast<double>(fs::file_size(path));
  CALDERA_MPI(MPI_Bcast(&bytes, 1, MPI_DOUBLE, 0, comm));
  CALDERA_MPI(MPI_Barrier(comm));
  t0 = MPI_Wtime();
  const Checkpoint<3> c = readCheckpoint<3>(comm, path);
  CALDERA_MPI(MPI_Barrier(comm));
  const double readSeconds = MPI_Wtime() - t0;
  t0 = MPI_Wtime();
  sim.restore(path);
  CALDERA_MPI(MPI_Barrier(comm));
  const double restoreSeconds = MPI_Wtime() - t0;
  say("checkpoint %.1f MB (%.0f bytes/particle): write %.3f s = %.1f MB/s (incl. fsync), read %.3f s = %.1f MB/s, "
      "restore (read + partition + migrate + grid) %.3f s\n",
      bytes / 1e6, bytes / particles, writeSeconds, bytes / 1e6 / writeSeconds, readSeconds,
      bytes / 1e6 / readSeconds, restoreSeconds);
  if (rank == 0) fs::remove(path);
  (void)c;
  const std::string stages = sim.summary();  // collective
  if (rank == 0) std::cout << stages;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  int code = 1;
  try {
    code = bench(PETSC_COMM_WORLD);
  } catch (const std::exception& e) {
    std::cerr << "bench_parallel: " << e.what() << "\n";
  }
  PetscCall(PetscFinalize());
  return code;
}
