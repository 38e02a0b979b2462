// Parallel costs of a 3D sand scene (a block of sand thrown onto a sticky floor; mechanics, gravity,
// plasticity; METIS partitioner): partition (METIS and SFC) and migration per rebalance, the halo
// per rank, checkpoint write/read bandwidth, and the step timing for strong scaling.
// Run it on 1 and 2 ranks and compare (docs/scaling.md):
//   mpirun -n 1 build/bench_parallel
//   mpirun -n 2 build/bench_parallel
// Options: -dx <m> (0.01: 64000 particles), -steps <n> (30), -dir <path> (checkpoint directory,
// default the system temp dir), -block_size <B> (4).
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

std::string sceneText(double dx, int B) {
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
     << "parallel: {partitioner: metis, rebalance_threshold: 1.0e9}\n"
     << "output: {write: false}\n";
  return os.str();
}

double maxOver(MPI_Comm comm, double v) {
  double m;
  MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_MAX, comm);
  return m;
}
double sumOver(MPI_Comm comm, double v) {
  double m;
  MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_SUM, comm);
  return m;
}

int bench(MPI_Comm comm) {
  int rank, size;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  PetscReal dx = 0.01;
  PetscInt steps = 30, B = 4;
  char dirBuf[PETSC_MAX_PATH_LEN] = "";
  PetscBool haveDir = PETSC_FALSE;
  PetscOptionsGetReal(nullptr, nullptr, "-dx", &dx, nullptr);
  PetscOptionsGetInt(nullptr, nullptr, "-steps", &steps, nullptr);
  PetscOptionsGetInt(nullptr, nullptr, "-block_size", &B, nullptr);
  PetscOptionsGetString(nullptr, nullptr, "-dir", dirBuf, sizeof dirBuf, &haveDir);
  const std::string dir = haveDir ? std::string(dirBuf) : fs::temp_directory_path().string();
  const Scene scene = parseScene(sceneText(dx, static_cast<int>(B)), "bench-parallel-3d");
  auto say = [&](const char* fmt, auto... args) {
    if (rank == 0) std::printf(fmt, args...);
  };

  MPI_Barrier(comm);
  double t0 = MPI_Wtime();
  Simulation<3> sim(comm, scene);
  const double setup = maxOver(comm, MPI_Wtime() - t0);
  const Index particles = sim.totals().particles;
  say("bench_parallel: 3D sand, %lld particles, dx %g, B %d, %d rank(s); setup %.3f s\n",
      static_cast<long long>(particles), dx, static_cast<int>(B), size, setup);
  const RebalanceReport first = sim.lastRebalance();
  say("initial repartition SFC -> METIS (in the constructor): imbalance %.4f -> %.4f, edge cut %.0f, "
      "moved %lld particles, %.4f s\n",
      first.imbalance_before, first.imbalance_after, first.edge_cut, static_cast<long long>(first.moved),
      first.seconds);

  // Warm-up, then the timed steps.
  for (int s = 0; s < 2; ++s) sim.step(sim.stableTimeStep());
  MPI_Barrier(comm);
  t0 = MPI_Wtime();
  for (PetscInt s = 0; s < steps; ++s) sim.step(sim.stableTimeStep());
  MPI_Barrier(comm);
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

  // Partition cost on the current blocks.
  const int width = static_cast<int>(scene.kernel) + 1;
  const caldera::Vec<3>* x = sim.particles().as<caldera::Vec<3>>(sim.particles().x);
  MPI_Barrier(comm);
  t0 = MPI_Wtime();
  std::unordered_map<BlockKey, double> w;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) w[g.blockOf(g.baseNode(x[p], width))] += 1;
  const auto blocks = Partition::gather(comm, {w.begin(), w.end()});
  const double gatherSeconds = maxOver(comm, MPI_Wtime() - t0);
  const int face = g.nodesPerBlock() / g.lattice().B;
  const int reps = 5;
  t0 = MPI_Wtime();
  Partition sfc;
  for (int r = 0; r < reps; ++r) sfc = Partition::spaceFillingCurve(blocks, size);
  const double sfcSeconds = maxOver(comm, (MPI_Wtime() - t0) / reps);
  MPI_Barrier(comm);
  t0 = MPI_Wtime();
  Partition metis;
  for (int r = 0; r < reps; ++r) metis = metisPartition<3>(comm, blocks, size, sfc, face);
  const double metisSeconds = maxOver(comm, (MPI_Wtime() - t0) / reps);
  const PartitionQuality qs = partitionQuality<3>(blocks, sfc, size, face);
  const PartitionQuality qm = partitionQuality<3>(blocks, metis, size, face);
  say("partition of %zu blocks: gather %.2e s; SFC %.2e s (imbalance %.4f, edge cut %.0f); "
      "METIS %.2e s incl. broadcast (imbalance %.4f, edge cut %.0f)\n",
      blocks.size(), gatherSeconds, sfcSeconds, qs.imbalance, qs.edge_cut, metisSeconds, qm.imbalance, qm.edge_cut);
  const RebalanceReport r = sim.rebalance();
  say("rebalance() after %ld steps: imbalance %.4f -> %.4f, edge cut %.0f, moved %lld particles, %.4f s\n",
      sim.steps(), r.imbalance_before, r.imbalance_after, r.edge_cut, static_cast<long long>(r.moved), r.seconds);

  // Checkpoint bandwidth.
  char name[64];
  std::snprintf(name, sizeof name, "/bench_parallel_np%d.h5", size);
  const std::string path = dir + name;
  MPI_Barrier(comm);
  t0 = MPI_Wtime();
  sim.checkpoint(path);
  MPI_Barrier(comm);
  const double writeSeconds = MPI_Wtime() - t0;
  double bytes = 0;
  if (rank == 0) bytes = static_cast<double>(fs::file_size(path));
  MPI_Bcast(&bytes, 1, MPI_DOUBLE, 0, comm);
  MPI_Barrier(comm);
  t0 = MPI_Wtime();
  const Checkpoint<3> c = readCheckpoint<3>(comm, path, hashScene(scene.text));
  MPI_Barrier(comm);
  const double readSeconds = MPI_Wtime() - t0;
  t0 = MPI_Wtime();
  sim.restore(path);
  MPI_Barrier(comm);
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
