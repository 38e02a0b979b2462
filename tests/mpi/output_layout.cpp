// Frame files do not depend on the rank count: the 2-rank output (particles spread over the
// ranks in any order) equals the 1-rank output value for value, dataset for dataset.
#include "core/error.hpp"
#include "io/hdf5_file.hpp"
#include "io/output.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace caldera;
namespace fs = std::filesystem;

namespace {

int worldRank() {
  int r;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

double value(Index id, int field, int c) { return std::sin(0.37 * id + 1.7 * field + 0.11 * c) * (1 + id); }

// Particles with the given ids and effect fields; every value is a function of (id, field, comp).
template <int D>
Particles<D> makeParticles(const std::vector<Index>& ids) {
  Particles<D> p;
  p.add("F", D * D, FieldKind::Real, "1");
  p.add("C", D * D, FieldKind::Real, "1/s");
  p.add("temperature", 1, FieldKind::Real, "K");
  p.add("plastic_strain", 1, FieldKind::Real, "1");
  p.add("return_case", 1, FieldKind::Integer, "1");
  p.resize(ids.size());
  for (std::size_t f = 0; f < p.fields().size(); ++f) {
    Field& field = p.fields()[f];
    for (std::size_t q = 0; q < ids.size(); ++q)
      for (int c = 0; c < field.components; ++c) {
        const std::size_t k = q * field.components + c;
        if (field.kind == FieldKind::Integer)
          field.integers[k] = field.name == "id" ? std::int64_t(ids[q]) : std::int64_t((ids[q] * 7 + f) % 5);
        else
          field.values[k] = value(ids[q], int(f), c);
      }
  }
  return p;
}

std::vector<Index> idsWhere(Index n, const std::function<bool(Index)>& keep, bool reverse) {
  std::vector<Index> ids;
  for (Index i = 0; i < n; ++i)
    if (keep(i)) ids.push_back(i);
  if (reverse) std::reverse(ids.begin(), ids.end());
  return ids;
}

void resetDir(const std::string& dir) {
  if (worldRank() == 0) fs::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
}

// Compares two frame files: root attributes, field list, and every dataset value for value.
void expectSameFrame(const std::string& a, const std::string& b) {
  h5::Id fa = h5::openFileSerial(a), fb = h5::openFileSerial(b);
  for (const char* attr : {"version", "step", "frame", "dimension", "particles"})
    EXPECT_EQ(h5::readIntAttribute(fa, attr, a), h5::readIntAttribute(fb, attr, b)) << attr;
  EXPECT_EQ(h5::readDoubleAttribute(fa, "time", a), h5::readDoubleAttribute(fb, "time", b));
  EXPECT_EQ(h5::readStringAttribute(fa, "format", a), h5::readStringAttribute(fb, "format", b));
  h5::Id ga = h5::openGroup(fa, "particles", a), gb = h5::openGroup(fb, "particles", b);
  const std::string names = h5::readStringAttribute(ga, "field_names", a);
  ASSERT_EQ(names, h5::readStringAttribute(gb, "field_names", b));
  for (const std::string& name : splitNames(names)) {
    h5::Id da = h5::openDataset(ga, name, a), db = h5::openDataset(gb, name, b);
    ASSERT_EQ(h5::shape(da, a), h5::shape(db, b)) << name;
    ASSERT_EQ(h5::isInteger(da, a), h5::isInteger(db, b)) << name;
    EXPECT_EQ(h5::readStringAttribute(da, "unit", a), h5::readStringAttribute(db, "unit", b));
    if (h5::isInteger(da, a)) {
      EXPECT_EQ(h5::readAllInt(da, a), h5::readAllInt(db, b)) << name;
    } else {
      const auto va = h5::readAllDouble(da, a), vb = h5::readAllDouble(db, b);
      ASSERT_EQ(va.size(), vb.size());
      EXPECT_EQ(0, std::memcmp(va.data(), vb.data(), va.size() * sizeof(double))) << name;
    }
  }
}

// The file holds exactly the generated values in id order, F as F[p][i][j].
template <int D>
void expectValues(const std::string& path, Index n) {
  const Particles<D> ref = makeParticles<D>(idsWhere(n, [](Index) { return true; }, false));
  h5::Id file = h5::openFileSerial(path);
  h5::Id group = h5::openGroup(file, "particles", path);
  for (const Field& f : ref.fields()) {
    h5::Id d = h5::openDataset(group, f.name, path);
    const auto shape = h5::shape(d, path);
    ASSERT_EQ(shape[0], hsize_t(n)) << f.name;
    if (f.components == D * D) {
      ASSERT_EQ(shape, (std::vector<hsize_t>{hsize_t(n), D, D})) << f.name;
      const auto v = h5::readAllDouble(d, path);
      for (Index p = 0; p < n; ++p)
        for (int i = 0; i < D; ++i)
          for (int j = 0; j < D; ++j)  // Eigen column-major (i + j*D) -> file row-major
            ASSERT_EQ(v[p * D * D + i * D + j], f.values[p * D * D + i + j * D]) << f.name;
    } else if (f.kind == FieldKind::Integer) {
      const auto v = h5::readAllInt(d, path);
      ASSERT_EQ(v.size(), f.integers.size());
      for (std::size_t k = 0; k < v.size(); ++k) ASSERT_EQ(v[k], f.integers[k]) << f.name;
    } else {
      const auto v = h5::readAllDouble(d, path);
      ASSERT_EQ(v.size(), f.values.size());
      for (std::size_t k = 0; k < v.size(); ++k) ASSERT_EQ(v[k], f.values[k]) << f.name;
    }
    EXPECT_EQ(h5::readStringAttribute(d, "unit", path), f.unit);
  }
}

template <int D>
void oneRankEqualsTwoRanks(const std::string& tag, Index n,
                           const std::function<bool(Index)>& onRank0) {
  const std::string one = "output_layout_" + tag + "_np1", two = "output_layout_" + tag + "_np2";
  resetDir(one);
  resetDir(two);
  const int rank = worldRank();
  MPI_Comm sub;
  MPI_Comm_split(MPI_COMM_WORLD, rank, 0, &sub);
  if (rank == 0) {  // rank 0 alone, holding every particle (in reverse id order)
    FrameWriter<D> w(sub, one);
    const Particles<D> all = makeParticles<D>(idsWhere(n, [](Index) { return true; }, true));
    w.write(all, 0.0, 0, 0);
    w.write(all, 0.125, 40, 1);
  }
  MPI_Comm_free(&sub);
  MPI_Barrier(MPI_COMM_WORLD);

  FrameWriter<D> w(MPI_COMM_WORLD, two);
  const Particles<D> mine = makeParticles<D>(
      idsWhere(n, [&](Index i) { return onRank0(i) == (rank == 0); }, rank == 1));
  const Particles<D> before = mine;
  w.write(mine, 0.0, 0, 0);
  w.write(mine, 0.125, 40, 1);
  // The simulation's particles are untouched.
  ASSERT_EQ(mine.size(), before.size());
  for (std::size_t f = 0; f < mine.fields().size(); ++f)
    EXPECT_TRUE(mine.fields()[f].values == before.fields()[f].values &&
                mine.fields()[f].integers == before.fields()[f].integers);
  MPI_Barrier(MPI_COMM_WORLD);

  for (int frame : {0, 1}) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.h5", frame);
    expectSameFrame(one + "/" + name, two + "/" + name);
    expectValues<D>(two + "/" + name, n);
    EXPECT_FALSE(fs::exists(two + "/" + name + ".tmp"));
  }
  EXPECT_TRUE(fs::exists(two + "/particles.xdmf"));
  EXPECT_FALSE(fs::exists(two + "/particles.xdmf.tmp"));
}

}  // namespace

TEST(OutputLayout, TwoRanksEqualOneRank2D) {
  oneRankEqualsTwoRanks<2>("2d", 1001, [](Index i) { return i % 2 == 0; });
}

TEST(OutputLayout, TwoRanksEqualOneRank3D) {
  oneRankEqualsTwoRanks<3>("3d", 777, [](Index i) { return i % 2 == 0; });
}

// Uneven: rank 0 holds only the last few ids, so almost everything moves.
TEST(OutputLayout, UnevenDistribution3D) {
  oneRankEqualsTwoRanks<3>("uneven", 500, [](Index i) { return i >= 497; });
}

// A rank without particles still takes part.
TEST(OutputLayout, EmptyRank2D) {
  oneRankEqualsTwoRanks<2>("empty", 64, [](Index) { return false; });
}

TEST(OutputLayout, UncreatableDirectoryIsInputError) {
  const std::string blocker = "output_layout_blocker";
  if (worldRank() == 0) std::ofstream(blocker) << "a file, not a directory\n";
  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_THROW(FrameWriter<2>(MPI_COMM_WORLD, blocker + "/frames"), InputError);
}

TEST(OutputLayout, DuplicateIdsAreRefused) {
  const std::string dir = "output_layout_dup";
  resetDir(dir);
  FrameWriter<2> w(MPI_COMM_WORLD, dir);
  // Both ranks hold ids 0..9: 20 particles but only ids 0..9, so ids are not dense and unique.
  const Particles<2> p = makeParticles<2>(idsWhere(10, [](Index) { return true; }, false));
  EXPECT_THROW(w.write(p, 0, 0, 0), std::runtime_error);
  EXPECT_FALSE(fs::exists(w.framePath(0)));
}
