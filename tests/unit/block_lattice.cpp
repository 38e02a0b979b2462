// The Morton key of a block (BlockLattice::key, coords) against its definition, bit b of axis a at
// bit D*b + a of the key, over random and extreme coordinates in 2D and 3D: the key orders the
// partition's curve, so a fast key must equal the definition bit for bit (and coords invert it).
#include "core/block_lattice.hpp"

#include <gtest/gtest.h>

#include <random>

namespace caldera {
namespace {

template <int D>
BlockKey keyByDefinition(const IVec<D>& b) {
  constexpr int bits = D == 2 ? 32 : 21;
  BlockKey k = 0;
  for (int bit = 0; bit < bits; ++bit)
    for (int a = 0; a < D; ++a) k |= static_cast<BlockKey>((b[a] >> bit) & 1) << (bit * D + a);
  return k;
}

template <int D>
void checkKeys() {
  constexpr int bits = D == 2 ? 32 : 21;
  const int top = bits == 32 ? 0x7fffffff : (1 << bits) - 1;
  std::mt19937 rng(D);
  std::uniform_int_distribution<int> any(0, top), small(0, 300);
  for (int trial = 0; trial < 20000; ++trial) {
    IVec<D> b;
    for (int a = 0; a < D; ++a) b[a] = trial % 4 == 0 ? top : trial % 2 ? small(rng) : any(rng);
    const BlockKey k = BlockLattice<D>::key(b);
    ASSERT_EQ(k, keyByDefinition<D>(b)) << b.transpose();
    ASSERT_EQ(BlockLattice<D>::coords(k), b) << b.transpose();
  }
}

TEST(BlockLattice, MortonKey2D) { checkKeys<2>(); }
TEST(BlockLattice, MortonKey3D) { checkKeys<3>(); }

}  // namespace
}  // namespace caldera
