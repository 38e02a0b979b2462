// The heat kernel may be narrower than the grid's (heat.kernel <= kernel, e.g. linear heat under
// quadratic mechanics). The grid was activated for the mechanics stencil and gives each particle
// the block of that stencil's base node; a Stencil needs the block of its own base node. The
// narrower stencil's base lies 0 or 1 node above the wider one's per axis, so its block is the
// particle's block or a +1 neighbour, both local.
#pragma once
#include "grid/block_grid.hpp"

#include <stdexcept>
#include <vector>

namespace caldera {

template <int D>
std::vector<int> stencilBlocks(const BlockGrid<D>& grid, const Vec<D>* x, std::size_t count, int gridWidth,
                               int width) {
  const std::vector<int>& block = grid.particleBlock();
  if (width == gridWidth) return block;
  if (width > gridWidth) throw std::logic_error("heat kernel wider than the grid's kernel");
  const int log2B = grid.lattice().log2B;
  std::vector<int> out(count);
  for (std::size_t p = 0; p < count; ++p) {
    const IVec<D> wide = grid.baseNode(x[p], gridWidth), narrow = grid.baseNode(x[p], width);
    int shift = 0;
    for (int a = 0; a < D; ++a) shift |= ((narrow[a] >> log2B) - (wide[a] >> log2B)) << a;
    out[p] = grid.neighbourTable(block[p])[shift];
  }
  return out;
}

}  // namespace caldera
