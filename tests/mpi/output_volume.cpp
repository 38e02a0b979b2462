// What a frame and a checkpoint hold, in bytes: every field's dataset stores exactly particles x
// components x 8 bytes (no row twice, none missing, no padding), the file adds only HDF5's
// metadata, and 1 and 2 ranks write the same amount. (The old DISABLED bandwidth measurement is
// apps/bench/bench_output, with -checkpoint 1 for the checkpoint's write and read.)
#include "io/checkpoint.hpp"
#include "io/hdf5_file.hpp"
#include "io/output.hpp"
#include "io/redistribute.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>

#include <filesystem>
#include <sstream>

using namespace caldera;
namespace fs = std::filesystem;

namespace {

constexpr Index kParticles = 3001;

int rankOf(MPI_Comm c) {
  int r;
  MPI_Comm_rank(c, &r);
  return r;
}
int sizeOf(MPI_Comm c) {
  int s;
  MPI_Comm_size(c, &s);
  return s;
}

// The fields of a sand scene with heat, ids dealt round-robin over the ranks of comm.
Particles<3> particles(MPI_Comm comm) {
  Particles<3> p;
  p.add("F", 9, FieldKind::Real, "1");
  p.add("C", 9, FieldKind::Real, "1/s");
  p.add("temperature", 1, FieldKind::Real, "K");
  p.add("plastic_strain", 1, FieldKind::Real, "1");
  p.add("return_case", 1, FieldKind::Integer, "1");
  std::vector<Index> ids;
  for (Index i = rankOf(comm); i < kParticles; i += sizeOf(comm)) ids.push_back(i);
  p.resize(ids.size());
  for (auto& f : p.fields())
    for (std::size_t q = 0; q < ids.size(); ++q)
      for (int c = 0; c < f.components; ++c) {
        const std::size_t k = q * f.components + c;
        if (f.kind == FieldKind::Integer) f.integers[k] = f.name == "id" ? std::int64_t(ids[q]) : std::int64_t(ids[q] % 3);
        else f.values[k] = 1e-3 * ids[q] + c;
      }
  return p;
}

struct Volume {
  hsize_t stored = 0;  // bytes in the datasets of /particles
  std::uintmax_t file = 0;
  int datasets = 0;
};

// Sums the storage of every dataset under group (a frame's /particles, a checkpoint's).
Volume volumeOf(const std::string& path, const std::string& group) {
  Volume v;
  v.file = fs::file_size(path);
  h5::Id f = h5::openFileSerial(path);
  h5::Id g = h5::openGroup(f, group, path);
  H5G_info_t info;
  EXPECT_GE(H5Gget_info(g, &info), 0);
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[256];
    EXPECT_GT(H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name, H5P_DEFAULT), 0);
    H5O_info_t o;
    EXPECT_GE(H5Oget_info_by_name(g, name, &o, H5P_DEFAULT), 0);
    if (o.type != H5O_TYPE_DATASET) continue;
    h5::Id d = h5::openDataset(g, name, path);
    v.stored += H5Dget_storage_size(d);
    ++v.datasets;
  }
  return v;
}

// Writes a frame and a checkpoint on comm into dir; rank 0 of comm measures them.
void writeBoth(MPI_Comm comm, const std::string& dir, Volume& frame, Volume& checkpoint) {
  const Particles<3> p = particles(comm);
  {
    FrameWriter<3> w(comm, dir);
    w.write(p, 0.0, 0, 0);
    writeCheckpoint<3>(comm, dir + "/checkpoint.h5", p, {1.0, 10, 1e-3, 1, std::nullopt, SavedPartition{}}, "volume");
    MPI_Barrier(comm);
    if (rankOf(comm) == 0) {
      frame = volumeOf(w.framePath(0), "particles");
      checkpoint = volumeOf(dir + "/checkpoint.h5", "particles");
    }
  }
}

}  // namespace

TEST(OutputVolume, FramesAndCheckpointsHoldTheParticlesOnceOnOneAndTwoRanks) {
  const int rank = rankOf(MPI_COMM_WORLD);
  const std::string one = "output_volume_np1", two = "output_volume_np2";
  if (rank == 0) fs::remove_all(one), fs::remove_all(two);
  MPI_Barrier(MPI_COMM_WORLD);
  Volume frame1, ck1, frame2, ck2;
  MPI_Comm self;
  MPI_Comm_split(MPI_COMM_WORLD, rank == 0 ? 0 : MPI_UNDEFINED, 0, &self);
  if (rank == 0) {
    writeBoth(self, one, frame1, ck1);
    MPI_Comm_free(&self);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  writeBoth(MPI_COMM_WORLD, two, frame2, ck2);
  if (rank != 0) return;

  const Particles<3> p = particles(MPI_COMM_SELF);
  const hsize_t payload = hsize_t(kParticles) * 8 * p.wordsPerParticle();
  EXPECT_EQ(frame1.datasets, static_cast<int>(p.fields().size()));
  EXPECT_EQ(frame1.stored, payload);
  EXPECT_EQ(frame2.stored, payload);
  EXPECT_EQ(frame2.datasets, frame1.datasets);
  // Metadata only on top: attributes, names, units (a few KiB), not a second copy of anything.
  EXPECT_LT(frame1.file, payload + 64 * 1024);
  EXPECT_LT(frame2.file, payload + 64 * 1024);
  // A checkpoint holds every particle field once as well (its solver state is in attributes and
  // other groups).
  EXPECT_EQ(ck1.stored, payload);
  EXPECT_EQ(ck2.stored, payload);
  EXPECT_LT(ck2.file, payload + 64 * 1024);
  std::printf("%lld particles, %zu fields: %llu bytes of particle data; frame file %ju (1 rank) %ju (2 ranks), "
              "checkpoint %ju / %ju\n",
              static_cast<long long>(kParticles), p.fields().size(), static_cast<unsigned long long>(payload),
              frame1.file, frame2.file, ck1.file, ck2.file);
  fs::remove_all(one);
  fs::remove_all(two);
}
