// I/O bandwidth measurement, disabled by default (it writes ~0.5 GB). Run with
//   mpirun -n 1 build/tests/mpi_output_bandwidth --gtest_also_run_disabled_tests
//   mpirun -n 2 build/tests/mpi_output_bandwidth --gtest_also_run_disabled_tests
// CALDERA_BENCH_PARTICLES overrides the particle count (default 1e6).
#include "io/checkpoint.hpp"
#include "io/output.hpp"
#include "io/redistribute.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

using namespace caldera;

TEST(OutputBandwidth, DISABLED_Frame3DAndCheckpoint) {
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const Index n = std::getenv("CALDERA_BENCH_PARTICLES")
                      ? std::atoll(std::getenv("CALDERA_BENCH_PARTICLES"))
                      : 1000000;
  Particles<3> p;
  p.add("F", 9, FieldKind::Real, "1");
  p.add("C", 9, FieldKind::Real, "1/s");
  p.add("temperature", 1, FieldKind::Real, "K");
  p.add("plastic_strain", 1, FieldKind::Real, "1");
  p.add("return_case", 1, FieldKind::Integer, "1");
  // Round-robin ids: every particle but a 1/size share changes rank in the redistribution.
  std::vector<Index> ids;
  for (Index i = rank; i < n; i += size) ids.push_back(i);
  p.resize(ids.size());
  for (auto& f : p.fields())
    for (std::size_t q = 0; q < ids.size(); ++q)
      for (int c = 0; c < f.components; ++c)
        f.values[q * f.components + c] = f.name == "id" ? double(ids[q]) : 1e-3 * ids[q] + c;
  const double bytes = double(n) * p.doublesPerParticle() * 8;
  const std::string dir = "output_bandwidth_np" + std::to_string(size);

  FrameWriter<3> w(MPI_COMM_WORLD, dir);
  MPI_Barrier(MPI_COMM_WORLD);
  double t0 = MPI_Wtime();
  w.write(p, 0.0, 0, 0);
  MPI_Barrier(MPI_COMM_WORLD);
  const double frame_s = MPI_Wtime() - t0;

  const std::string ck = dir + "/checkpoint.h5";
  t0 = MPI_Wtime();
  writeCheckpoint<3>(MPI_COMM_WORLD, ck, p, {1.0, 10, 1e-3, 1}, "bench");
  MPI_Barrier(MPI_COMM_WORLD);
  const double ckw_s = MPI_Wtime() - t0;

  t0 = MPI_Wtime();
  Checkpoint<3> c = readCheckpoint<3>(MPI_COMM_WORLD, ck);
  MPI_Barrier(MPI_COMM_WORLD);
  const double ckr_s = MPI_Wtime() - t0;
  EXPECT_EQ(globalCount(MPI_COMM_WORLD, c.particles), n);

  if (rank == 0)
    std::printf("%lld particles, %d ranks, %.0f MB per file\n"
                "  frame write (redistribute + HDF5 + XDMF): %.3f s  %.0f MB/s\n"
                "  checkpoint write (incl. fsync):           %.3f s  %.0f MB/s\n"
                "  checkpoint read:                          %.3f s  %.0f MB/s\n",
                static_cast<long long>(n), size, bytes / 1e6, frame_s, bytes / 1e6 / frame_s,
                ckw_s, bytes / 1e6 / ckw_s, ckr_s, bytes / 1e6 / ckr_s);
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) std::filesystem::remove_all(dir);
}
