#include "scene/grid_limits.hpp"

#include "scene/scene.hpp"
#include "scene/schema.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace caldera {

std::string blockSizeProblem(const Scene& s) {
  const int B = s.block_size, order = static_cast<int>(s.kernel);
  const bool power = B > 0 && (B & (B - 1)) == 0;
  if (power && B >= order) return "";
  const double largest = schema::row("domain.block_size").range->hi;
  std::ostringstream os;
  os << "must be a power of two covering the " << kernelName(s.kernel) << " kernel's reach of "
     << order << " node(s) past a block (allowed:";
  for (int b = 1; b <= largest; b *= 2)
    if (b >= order) os << " " << b;
  os << "), got " << B;
  return os.str();
}

std::string domainProblem(const Scene& s, std::string& key) {
  const std::size_t D = static_cast<std::size_t>(s.dimension);
  const double maxBlocks = D == 3 ? 2097152.0 : 4294967296.0;  // 2^21 or 2^32 per axis (the key's bits)
  const char axes[] = "xyz";
  double nodes = 1;
  std::ostringstream os;
  os.precision(12);
  for (std::size_t a = 0; a < D; ++a) {
    const double cells = std::round((s.upper[a] - s.lower[a]) / s.dx);
    const double blocks = std::ceil((cells + 1) / s.block_size);
    nodes *= cells + 1;
    if (cells > kMaxCellsPerAxis || blocks > maxBlocks) {
      key = "upper";
      os << "the domain is " << cells << " cells of dx along " << axes[a] << " (" << blocks << " blocks of "
         << s.block_size << "); the lattice allows at most " << std::min(kMaxCellsPerAxis, maxBlocks * s.block_size - 1)
         << " cells per axis (" << (D == 3 ? "2^21 blocks in a 3D block key, " : "2^32 blocks in a 2D block key, ")
         << "2^30 cells for int node indices): use a larger dx or a smaller domain";
      return os.str();
    }
    const double far = std::max(std::fabs(s.lower[a]), std::fabs(s.upper[a]));
    if (far > kMaxCoordinateInCells * s.dx) {
      key = std::fabs(s.lower[a]) >= std::fabs(s.upper[a]) ? "lower" : "upper";
      os << "coordinates along " << axes[a] << " reach " << far << " m = " << far / s.dx
         << " cells of dx from the origin; at most 2^32 cells (" << kMaxCoordinateInCells * s.dx
         << " m) keep positions resolved to 1e-6 dx: move the domain towards the origin";
      return os.str();
    }
  }
  if (nodes > kMaxLatticeNodes) {
    key = "dx";
    os << "the lattice has " << nodes << " nodes; at most 2^62 (" << kMaxLatticeNodes
       << ") fit the 64-bit global node numbers: use a larger dx or a smaller domain";
    return os.str();
  }
  return "";
}

}  // namespace caldera
