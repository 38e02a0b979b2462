#include "sim/memory_estimate.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"
#include "core/strict_number.hpp"
#include "particles/seeding.hpp"
#include "sim/simulation.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace caldera {
namespace {

std::string bytes(double b) {
  std::ostringstream os;
  os.precision(3);
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (b >= 1024 && u < 6) {
    b /= 1024;
    ++u;
  }
  os << b << " " << units[u];
  return os.str();
}

}  // namespace

std::string MemoryEstimate::describe() const {
  std::ostringstream os;
  os.precision(3);
  os << bytes(total()) << " (" << particles << " particles x " << bytes_per_particle << " B + " << nodes
     << " grid nodes x " << bytes_per_node << " B)";
  return os.str();
}

MemoryEstimate estimateMemory(const Scene& s) {
  const int D = s.dimension, width = static_cast<int>(s.kernel) + 1;
  MemoryEstimate e;
  e.particles = estimateParticles(s);
  // The fields, plus the seeding's copy of each point (position, velocity, temperature, mass,
  // volume, material, id) before the particles move to their owners.
  e.bytes_per_particle = 8.0 * particleWords(s) + 8.0 * (2 * D + 5);
  // Blocks the bodies' stencils reach: each body's box (a sphere's bounding box), widened by the
  // stencil, in whole blocks plus one per axis for the +1 neighbours.
  const double blockEdge = s.block_size * s.dx;
  for (const BodySpec& b : s.bodies) {
    double blocks = 1;
    for (int a = 0; a < D; ++a) {
      double lo = s.lower[a], hi = s.upper[a];
      if (b.shape == Shape::Box) lo = b.lower[a], hi = b.upper[a];
      if (b.shape == Shape::Sphere) lo = b.center[a] - b.radius, hi = b.center[a] + b.radius;
      blocks *= std::ceil((hi - lo + width * s.dx) / blockEdge) + 1;
    }
    e.nodes += blocks * std::pow(s.block_size, D);
  }
  // Per node: momentum (and FLIP's or the linear remap's copy), the grid's index arrays, and with
  // heat the geometry and a matrix row of (2 width - 1)^D entries (value and column, COO copies).
  double perNode = 8.0 * 2 * (D + 1) + 16;
  if (s.has(Effect::Heat)) perNode += 8.0 * 12 + std::pow(2 * width - 1, D) * (8 + 8 + 8 + 4);
  e.bytes_per_node = perNode;
  return e;
}

double hostMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0;
}

double parseMemorySize(const std::string& option, const std::string& text) {
  std::string number = text;
  double unit = 1;
  if (!number.empty()) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(number.back())));
    const std::string units = "KMGT";
    const auto k = units.find(c);
    if (k != std::string::npos) {
      unit = std::pow(1024.0, static_cast<double>(k + 1));
      number.pop_back();
    }
  }
  const std::optional<double> v = strictNumber(number);
  if (!v || !(*v > 0))
    throw InputError("option " + option + " '" + text + "': expected a size > 0 in bytes, or with K, M, G or T (powers of 1024), such as 24G");
  return *v * unit;
}

void refuseIfTooLarge(MPI_Comm comm, const Scene& scene, const MemoryEstimate& e, double maxBytes) {
  int size = 1, local = 1, rank = 0;
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  MPI_Comm host;
  CALDERA_MPI(MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &host));
  const int sized = MPI_Comm_size(host, &local);
  CALDERA_MPI(MPI_Comm_free(&host));  // freed before a failed size is reported
  CALDERA_MPI(sized);
  // The work is spread evenly over the ranks: this host holds its ranks' share.
  const double share = e.total() * local / size, memory = hostMemory();
  double worst[2] = {memory > 0 ? share / memory : 0, 0}, all[2];
  CALDERA_MPI(MPI_Allreduce(worst, all, 2, MPI_DOUBLE, MPI_MAX, comm));
  std::ostringstream os;
  os.precision(3);
  if (maxBytes > 0 && e.total() > maxBytes)
    os << "needs about " << e.describe() << ", more than --max-memory " << bytes(maxBytes);
  else if (maxBytes <= 0 && all[0] > 1)
    os << "needs about " << e.describe() << ", " << all[0] << " times the memory of "
       << (size > local ? "a host (its ranks' share)" : "this machine") << " (" << bytes(memory)
       << "); give --max-memory to set the limit yourself";
  if (os.str().empty()) return;
  throw InputError(scene.file + ": the scene " + os.str() +
                   "; lower particles_per_cell, raise dx, shrink the bodies or run on more hosts");
}

}  // namespace caldera
