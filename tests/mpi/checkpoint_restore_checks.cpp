// A checkpoint's particle state is checked when a run is built from it: a real 2-rank checkpoint of
// an elastic block (after 5 steps) is damaged one value at a time with the HDF5 C API, and every
// damage must be refused with an InputError (exit 2) on every rank naming the dataset and the
// particle id, whichever rank the particle lands on: flipped bytes and a NaN in `position`, a
// position outside the domain, mass -1, a non-finite velocity, det F < 0, a material index that
// does not exist. The undamaged copy restores.
#include "../support/mechanics_scenes.hpp"

#include "core/error.hpp"
#include "io/hdf5_file.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstring>
#include <filesystem>
#include <limits>

namespace caldera {
using namespace caldera::testing;
namespace {
namespace fs = std::filesystem;

int rank() {
  int r;
  MPI_Comm_rank(PETSC_COMM_WORLD, &r);
  return r;
}

Scene block() {
  SceneText t;
  t.domain = "{lower: [0, 0], upper: [1, 1], dx: 0.05}";
  t.gravity = true;
  t.materials = jelly();
  t.bodies = "  - {shape: box, lower: [0.2, 0.2], upper: [0.8, 0.6], material: jelly}\n";
  return t.parse("restore-checks");
}

const std::string kGood = "restore_checks_good.h5", kBad = "restore_checks_bad.h5";

// The good checkpoint, written once (collective).
const Scene& checkpointed() {
  static const Scene scene = block();
  static bool written = false;
  if (!written) {
    Simulation<2> sim(PETSC_COMM_WORLD, scene);
    for (int s = 0; s < 5; ++s) sim.step(sim.stableTimeStep());
    sim.checkpoint(kGood);
    written = true;
  }
  return scene;
}

// A copy of the good checkpoint with `row` of dataset `name` changed by `damage` (on the row's
// values as stored: doubles, or int64 for integer fields). Collective.
template <class T, class Damage>
void damaged(const std::string& name, hsize_t row, Damage damage) {
  checkpointed();
  if (rank() == 0) {
    fs::copy_file(kGood, kBad, fs::copy_options::overwrite_existing);
    h5::Id file = h5::openFileSerial(kBad, true);
    h5::Id group = h5::openGroup(file, "particles", kBad);
    h5::Id d(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
    h5::Id space(H5Dget_space(d), H5Sclose);
    hsize_t dims[3] = {1, 1, 1};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    hsize_t start[3] = {row, 0, 0}, count[3] = {1, dims[1], dims[2]};
    ASSERT_GE(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr), 0);
    const hsize_t n = rank == 1 ? 1 : rank == 2 ? dims[1] : dims[1] * dims[2];
    h5::Id memory(H5Screate_simple(1, &n, nullptr), H5Sclose);
    const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
    std::vector<T> values(n);
    ASSERT_GE(H5Dread(d, type, memory, space, H5P_DEFAULT, values.data()), 0);
    damage(values);
    ASSERT_GE(H5Dwrite(d, type, memory, space, H5P_DEFAULT, values.data()), 0);
  }
  MPI_Barrier(PETSC_COMM_WORLD);
}

// Builds a run from the damaged copy; expects an InputError naming the dataset and the particle.
void expectRefused(const std::string& dataset, long id, const char* what) {
  try {
    Simulation<2> sim(PETSC_COMM_WORLD, checkpointed(), kBad);
    ADD_FAILURE() << "restored a checkpoint with " << what;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (rank() == 0) std::printf("%s: %s\n", what, msg.c_str());
    EXPECT_NE(msg.find(kBad), std::string::npos) << msg;
    EXPECT_NE(msg.find("dataset " + dataset + ": particle " + std::to_string(id) + " "), std::string::npos) << msg;
  }
}

long particles() {
  checkpointed();
  Simulation<2> sim(PETSC_COMM_WORLD, checkpointed(), kGood);
  return sim.totals().particles;
}

TEST(CheckpointRestoreChecks, TheUndamagedCheckpointRestores) {
  checkpointed();
  Simulation<2> sim(PETSC_COMM_WORLD, checkpointed(), kGood);
  EXPECT_EQ(sim.steps(), 5);
}

TEST(CheckpointRestoreChecks, FlippedBytesInPosition) {
  const long last = particles() - 3;  // lands on rank 1
  damaged<double>("position", last, [](std::vector<double>& x) {
    unsigned char bytes[8];
    std::memcpy(bytes, &x[1], 8);
    bytes[7] ^= 0xFF;  // sign and high exponent bits: 0.3 becomes about -3e+306
    std::memcpy(&x[1], bytes, 8);
  });
  expectRefused("position", last, "flipped bytes in position");
  damaged<double>("position", 4, [](std::vector<double>& x) { x[0] = std::numeric_limits<double>::quiet_NaN(); });
  expectRefused("position", 4, "a NaN position");
  damaged<double>("position", 6, [](std::vector<double>& x) { x[0] = 1.5; });
  expectRefused("position", 6, "a position outside the domain");
}

TEST(CheckpointRestoreChecks, MassVelocityDeformationAndMaterial) {
  const long n = particles();
  damaged<double>("mass", n - 1, [](std::vector<double>& m) { m[0] = -1; });
  expectRefused("mass", n - 1, "mass -1");
  damaged<double>("velocity", 2, [](std::vector<double>& v) { v[1] = std::numeric_limits<double>::infinity(); });
  expectRefused("velocity", 2, "an infinite velocity");
  damaged<double>("F", n / 2 + 1, [](std::vector<double>& F) { F = {1, 0, 0, -1}; });
  expectRefused("F", n / 2 + 1, "det F < 0");
  damaged<std::int64_t>("material", 3, [](std::vector<std::int64_t>& m) { m[0] = 7; });
  expectRefused("material", 3, "a material that does not exist");
}

}  // namespace
}  // namespace caldera
