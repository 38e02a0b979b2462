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

  // Morton key: bits of the block coordinates interleaved (21 bits per axis in 3D, 32 in 2D).
  static BlockKey key(const IVec<D>& b) {
    BlockKey k = 0;
    constexpr int bits = D == 2 ? 32 : 21;
    for (int bit = 0; bit < bits; ++bit)
      for (int a = 0; a < D; ++a) k |= static_cast<BlockKey>((b[a] >> bit) & 1) << (bit * D + a);
    return k;
  }
  static IVec<D> coords(BlockKey k) {
    IVec<D> b = IVec<D>::Zero();
    constexpr int bits = D == 2 ? 32 : 21;
    for (int bit = 0; bit < bits; ++bit)
      for (int a = 0; a < D; ++a) b[a] |= static_cast<int>((k >> (bit * D + a)) & 1) << bit;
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
};

}  // namespace caldera
