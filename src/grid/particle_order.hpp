// The canonical particle order: by the block of the kernel stencil's base node, then by id. P2G
// and the heat assembly sum in particle order, so with this order a sum depends only on the state,
// not on its history (a restarted run repeats the straight one bit for bit) nor on the order in
// which migration delivered the particles.
#pragma once
#include "grid/block_grid.hpp"
#include "particles/particles.hpp"

#include <algorithm>
#include <numeric>
#include <utility>
#include <vector>

namespace caldera {

// Sorts P into the canonical order for a stencil of `width` nodes per axis (nothing moves when
// it is already sorted).
template <int D>
void sortCanonically(const BlockGrid<D>& grid, Particles<D>& P, int width) {
  const Vec<D>* x = P.template as<Vec<D>>(P.x);
  const std::int64_t* id = P.integers(P.id);
  std::vector<std::pair<BlockKey, std::int64_t>> key(P.size());
  bool sorted = true;
  for (std::size_t p = 0; p < P.size(); ++p) {
    key[p] = {grid.blockOf(grid.baseNode(x[p], width)), id[p]};
    sorted = sorted && (p == 0 || key[p - 1] < key[p]);
  }
  if (sorted) return;
  std::vector<std::size_t> order(P.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  P.permute(order);
}

}  // namespace caldera
