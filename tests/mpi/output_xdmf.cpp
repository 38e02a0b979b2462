// The XDMF index points at datasets that exist, with the shapes it declares, for every frame;
// it is a temporal collection with a Polyvertex topology that has its connectivity.
#include "io/hdf5_file.hpp"
#include "io/output.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

using namespace caldera;
namespace fs = std::filesystem;

namespace {

int worldRank() {
  int r;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// Every rank holds the ids of its parity, out of n.
template <int D>
Particles<D> parityParticles(Index n) {
  Particles<D> p;
  p.add("F", D * D, FieldKind::Real, "1");
  p.add("temperature", 1, FieldKind::Real, "K");
  p.add("return_case", 1, FieldKind::Integer, "1");
  p.add("odd", 5, FieldKind::Real, "1");  // a component count that is neither vector nor tensor
  const int rank = worldRank();
  std::vector<Index> ids;
  for (Index i = rank; i < n; i += 2) ids.push_back(i);
  p.resize(ids.size());
  for (std::size_t q = 0; q < ids.size(); ++q) {
    p.integers(p.id)[q] = std::int64_t(ids[q]);
    for (int d = 0; d < D; ++d) p.data(p.x)[q * D + d] = 0.01 * ids[q] + d;
  }
  return p;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<hsize_t> parseDims(const std::string& s) {
  std::vector<hsize_t> out;
  std::stringstream in(s);
  hsize_t v;
  while (in >> v) out.push_back(v);
  return out;
}

struct Reference {
  std::string context;  // "Topology", "Geometry" or the Attribute's type
  std::vector<hsize_t> dims;
  std::string file, dataset, number_type;
};

// Minimal parse: every DataItem with the element that encloses it.
std::vector<Reference> references(const std::string& xml) {
  std::vector<Reference> out;
  const std::regex item(
      "<(Topology|Geometry|Attribute)([^>]*)>\\s*<DataItem Dimensions=\"([^\"]*)\" "
      "NumberType=\"([^\"]*)\" Precision=\"8\" Format=\"HDF\">([^:<]*):([^<]*)</DataItem>");
  for (std::sregex_iterator it(xml.begin(), xml.end(), item), end; it != end; ++it) {
    const std::smatch& m = *it;
    std::string context = m[1];
    std::smatch type;
    const std::string attrs = m[2];
    if (context == "Attribute" &&
        std::regex_search(attrs, type, std::regex("AttributeType=\"([^\"]*)\"")))
      context = type[1];
    out.push_back({context, parseDims(m[3]), m[5], m[6], m[4]});
  }
  return out;
}

template <int D>
void checkIndex(const std::string& dir, Index n, const std::vector<double>& times) {
  const std::string xml = readText(dir + "/particles.xdmf");
  ASSERT_FALSE(xml.empty());
  EXPECT_NE(xml.find("CollectionType=\"Temporal\""), std::string::npos);
  // One uniform grid per frame, with its time.
  const std::regex time("<Time Value=\"([^\"]*)\"/>");
  std::vector<double> found;
  for (std::sregex_iterator it(xml.begin(), xml.end(), time), end; it != end; ++it)
    found.push_back(std::stod((*it)[1]));
  EXPECT_EQ(found, times);

  const std::vector<Reference> refs = references(xml);
  const Particles<D> sample;
  // Per frame: topology, geometry and one attribute per field except position (the geometry).
  const std::size_t per_frame = 2 + (sample.fields().size() + 4 - 1);
  EXPECT_EQ(refs.size(), times.size() * per_frame);
  int topologies = 0;
  for (const Reference& r : refs) {
    const std::string path = dir + "/" + r.file;
    ASSERT_TRUE(fs::exists(path)) << path;
    h5::Id file = h5::openFileSerial(path);
    ASSERT_TRUE(h5::exists(file, r.dataset, path)) << r.dataset;
    h5::Id d = h5::openDataset(file, r.dataset, path);
    const std::vector<hsize_t> shape = h5::shape(d, path);
    EXPECT_EQ(r.number_type == "Int", h5::isInteger(d, path)) << r.dataset;
    ASSERT_FALSE(shape.empty());
    EXPECT_EQ(shape[0], hsize_t(n)) << r.dataset;
    if (r.context == "Matrix") {
      // A Matrix attribute declares N x components over an N x ... dataset (ParaView reads
      // the components from the last dimension): same rows, same number of values.
      ASSERT_EQ(r.dims.size(), 2u) << r.dataset;
      hsize_t values = 1;
      for (std::size_t k = 1; k < shape.size(); ++k) values *= shape[k];
      EXPECT_EQ(r.dims[0], shape[0]) << r.dataset;
      EXPECT_EQ(r.dims[1], values) << r.dataset;
    } else {
      EXPECT_EQ(r.dims, shape) << r.context << " " << r.dataset;
    }
    if (r.context == "Topology") {
      ++topologies;
      // The connectivity is the id dataset, which is 0..N-1 in order.
      const auto ids = h5::readAllInt(d, path);
      for (Index i = 0; i < n; ++i) ASSERT_EQ(ids[i], i);
    }
    if (r.context == "Geometry") EXPECT_EQ(r.dataset, "/particles/position");
    if (r.context == "Tensor") EXPECT_EQ(shape, (std::vector<hsize_t>{hsize_t(n), 3, 3}));
  }
  EXPECT_EQ(topologies, int(times.size()));
  EXPECT_NE(xml.find(D == 2 ? "GeometryType=\"XY\"" : "GeometryType=\"XYZ\""), std::string::npos);
  EXPECT_NE(xml.find("TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(n) + "\""),
            std::string::npos);
}

template <int D>
void threeFramesThenRestart(const std::string& dir, Index n) {
  if (worldRank() == 0) fs::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  const Particles<D> p = parityParticles<D>(n);
  {
    FrameWriter<D> w(MPI_COMM_WORLD, dir);
    w.write(p, 0.0, 0, 0);
    w.write(p, 0.5, 10, 1);
    w.write(p, 1.0, 20, 2);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  checkIndex<D>(dir, n, {0.0, 0.5, 1.0});
  MPI_Barrier(MPI_COMM_WORLD);
  // A restarted run (new writer, same directory) from frame 1 keeps frame 0, replaces frame 1
  // and drops frame 2 from the index.
  {
    FrameWriter<D> w(MPI_COMM_WORLD, dir);
    w.write(p, 0.5, 10, 1);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  checkIndex<D>(dir, n, {0.0, 0.5});
}

}  // namespace

TEST(OutputXdmf, ReferencesExistWithTheirShapes2D) { threeFramesThenRestart<2>("output_xdmf_2d", 301); }

TEST(OutputXdmf, ReferencesExistWithTheirShapes3D) { threeFramesThenRestart<3>("output_xdmf_3d", 250); }
