// The limits of the block lattice (core/block_lattice.hpp) as the code is built, checked when a
// scene is read so that a scene past them is refused instead of running silently wrong:
//  - block_size: node() and reachBits() take a node's block and its offset in it by shift and
//    mask, so B must be a power of two; a stencil of width kernel + 1 nodes must reach at most the
//    +1 neighbour block along each axis (offset B - 1 + width - 1 < 2B), so B >= the kernel order.
//  - block keys: the Morton key interleaves 21 bits per axis in 3D (32 in 2D), so a domain of more
//    blocks per axis than that makes distinct blocks share a key.
//  - node indices are int (at most 2^30 cells per axis, leaving room for the stencil's offsets), and
//    heat numbers the lattice's nodes globally in 64 bits (at most 2^62 nodes in all).
//  - positions are doubles in metres: a coordinate of magnitude beyond 2^32 dx resolves positions
//    more coarsely than 1e-6 dx (the stencil weights and the temperature limiter then see noise).
#pragma once
#include <string>

namespace caldera {

struct Scene;

inline constexpr double kMaxCellsPerAxis = 1073741824.0;   // 2^30
inline constexpr double kMaxLatticeNodes = 4611686018427387904.0;  // 2^62
inline constexpr double kMaxCoordinateInCells = 4294967296.0;      // 2^32

// Why domain.block_size does not fit the kernel ("" when it does).
std::string blockSizeProblem(const Scene& s);
// Why the domain is past a lattice limit ("" when it is not): the key of the domain to name goes to
// `key` ("upper", "lower" or "dx").
std::string domainProblem(const Scene& s, std::string& key);

}  // namespace caldera
