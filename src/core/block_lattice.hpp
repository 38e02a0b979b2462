// The background grid as a lattice of blocks of B^D nodes. Node (i, j, k) sits at lower + dx*(i, j, k);
// block coordinates are node coordinates divided by B. Blocks are named by a 64-bit key; the key
// order is a Morton (Z-order) curve so that the space-filling-curve partition is a split of keys.
#pragma once
#include "core/types.hpp"

namespace caldera {

using BlockKey = std::uint64_t;

template <int D>
struct BlockLattice {
  Vec<D> lower;
  double dx = 0;
  int B = 4;         // nodes per block edge (a power of two)
  int log2B = 2;
  IVec<D> nodes;     // node count per axis
  IVec<D> blocks;    // block count per axis

  BlockLattice() = default;
  BlockLattice(const Vec<D>& lo, const Vec<D>& hi, double h, int blockSize) : lower(lo), dx(h), B(blockSize) {
    log2B = 0;
    while ((1 << log2B) < B) ++log2B;
    for (int a = 0; a < D; ++a) {
      nodes[a] = static_cast<int>(std::llround((hi[a] - lo[a]) / h)) + 1;
      blocks[a] = (nodes[a] + B - 1) / B;
    }
  }

  int nodesPerBlock() const { return 1 << (D * log2B); }

  // Morton key: bits of the block coordinates interleaved (21 bits per axis in 3D, 32 in 2D). The
  // bits are spread by shifts and masks, not a loop over the 63 bits: distribute() and the grid
  // reuse check compute a key per particle per step.
  static BlockKey key(const IVec<D>& b) {
    BlockKey k = 0;
    for (int a = 0; a < D; ++a) k |= spread(static_cast<std::uint32_t>(b[a])) << a;
    return k;
  }
  static IVec<D> coords(BlockKey k) {
    IVec<D> b;
    for (int a = 0; a < D; ++a) b[a] = static_cast<int>(gather(k >> a));
    return b;
  }
  // Calls f(key) for each block sharing a face with block k (none below coordinate 0).
  template <class F>
  static void forEachFaceNeighbour(BlockKey k, F f) {
    const IVec<D> c = coords(k);
    for (int a = 0; a < D; ++a)
      for (int s : {-1, 1}) {
        IVec<D> n = c;
        n[a] += s;
        if (n[a] >= 0) f(key(n));
      }
  }
  bool inside(const IVec<D>& b) const { return (b.array() >= 0).all() && (b.array() < blocks.array()).all(); }

  // Node coordinates of local node `n` (0 .. B^D-1, x fastest) of block b.
  IVec<D> node(const IVec<D>& b, int n) const {
    IVec<D> i;
    for (int a = 0; a < D; ++a) i[a] = (b[a] << log2B) + ((n >> (a * log2B)) & (B - 1));
    return i;
  }
  Vec<D> position(const IVec<D>& node) const { return lower + dx * node.template cast<double>(); }

 private:
  // Bit i of v to bit D*i of the result (the low 21 bits in 3D, 32 in 2D), and back.
  static BlockKey spread(BlockKey v) {
    if constexpr (D == 3) {
      v &= 0x1fffff;
      v = (v | v << 32) & 0x1f00000000ffffULL;
      v = (v | v << 16) & 0x1f0000ff0000ffULL;
      v = (v | v << 8) & 0x100f00f00f00f00fULL;
      v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
      v = (v | v << 2) & 0x1249249249249249ULL;
    } else {
      v &= 0xffffffffULL;
      v = (v | v << 16) & 0x0000ffff0000ffffULL;
      v = (v | v << 8) & 0x00ff00ff00ff00ffULL;
      v = (v | v << 4) & 0x0f0f0f0f0f0f0f0fULL;
      v = (v | v << 2) & 0x3333333333333333ULL;
      v = (v | v << 1) & 0x5555555555555555ULL;
    }
    return v;
  }
  static std::uint32_t gather(BlockKey v) {
    if constexpr (D == 3) {
      v &= 0x1249249249249249ULL;
      v = (v | v >> 2) & 0x10c30c30c30c30c3ULL;
      v = (v | v >> 4) & 0x100f00f00f00f00fULL;
      v = (v | v >> 8) & 0x1f0000ff0000ffULL;
      v = (v | v >> 16) & 0x1f00000000ffffULL;
      v = (v | v >> 32) & 0x1fffffULL;
    } else {
      v &= 0x5555555555555555ULL;
      v = (v | v >> 1) & 0x3333333333333333ULL;
      v = (v | v >> 2) & 0x0f0f0f0f0f0f0f0fULL;
      v = (v | v >> 4) & 0x00ff00ff00ff00ffULL;
      v = (v | v >> 8) & 0x0000ffff0000ffffULL;
      v = (v | v >> 16) & 0xffffffffULL;
    }
    return static_cast<std::uint32_t>(v);
  }
};

}  // namespace caldera
