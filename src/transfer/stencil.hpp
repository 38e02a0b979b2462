// The nodes a particle talks to: their local indices, weights N_i(x_p), offsets x_i - x_p and
// shape-function gradients (MLS for quadratic/cubic, exact for linear). P2G and G2P of every
// effect iterate over a Stencil, so the kernel is written once for all fields and dimensions.
#pragma once
#include "grid/block_grid.hpp"
#include "interp/bspline.hpp"

#include <type_traits>

namespace caldera {

// The stencil one axis at a time: a node's weight, offset and place are products and tuples of
// these. The MLS transfers run over them in nested loops (a node's quantities are sums of per-axis
// terms), the generic Stencil below expands them node by node.
template <int D, class Kernel>
struct AxisStencil {
  static constexpr int width = Kernel::width;
  double w[D][width], dw[D][width];
  double off[D][width];       // (x_i - x_p) along the axis
  int shift[D][width];        // bit a set when the node lies in the +1 neighbour block along axis a
  int place[D][width];        // the node's coordinate in its block, at bit a * log2B
  const int* neighbours;      // grid.neighbourTable(block)

  void compute(const BlockGrid<D>& grid, const Vec<D>& x, int block) {
    const auto& lat = grid.lattice();
    for (int a = 0; a < D; ++a) {
      const double xg = (x[a] - lat.lower[a]) / lat.dx;
      const int base = Kernel::weights(xg, w[a], dw[a]);
      const int inBlock = base & (lat.B - 1);
      for (int i = 0; i < width; ++i) {
        off[a][i] = (base + i - xg) * lat.dx;
        shift[a][i] = ((inBlock + i) >> lat.log2B) << a;
        place[a][i] = ((inBlock + i) & (lat.B - 1)) << (a * lat.log2B);
      }
    }
    neighbours = grid.neighbourTable(block);
  }
  // Local node index of the node (i, j, k) given its shift and place bits over the axes.
  int node(int shiftBits, int placeBits, int nodesPerBlock) const {
    return neighbours[shiftBits] * nodesPerBlock + placeBits;
  }
};

// Loops over the nodes of an AxisStencil, axis D-1 outermost, axis 0 innermost: enter(a, i) and
// leave(a, i) as the loop along axis a > 0 enters and leaves its index i, leaf(w, i, node) at each
// node with its weight N_i, its index i along axis 0 and its local index. The MLS transfers keep
// per-axis partial sums in enter/leave instead of recomputing them node by node.
template <int D, class Kernel, class Enter, class Leave, class Leaf>
inline void forEachNode(const AxisStencil<D, Kernel>& st, int nodesPerBlock, Enter enter, Leave leave, Leaf leaf) {
  constexpr int W = Kernel::width;
  auto loop = [&](auto self, auto level, double w, int shift, int place) -> void {
    constexpr int a = decltype(level)::value;
    for (int i = 0; i < W; ++i) {
      const double wi = w * st.w[a][i];
      if constexpr (a == 0) {
        leaf(wi, i, st.node(shift | st.shift[0][i], place | st.place[0][i], nodesPerBlock));
      } else {
        enter(a, i);
        self(self, std::integral_constant<int, a - 1>{}, wi, shift | st.shift[a][i], place | st.place[a][i]);
        leave(a, i);
      }
    }
  };
  loop(loop, std::integral_constant<int, D - 1>{}, 1.0, 0, 0);
}

template <int D, class Kernel, bool WithGradients = true>
struct Stencil {
  static constexpr int width = Kernel::width;
  static constexpr int size = D == 2 ? width * width : width * width * width;
  int node[size];
  double weight[size];
  Vec<D> offset[size];    // x_i - x_p
  Vec<D> gradient[size];  // grad Phi_i(x_p), filled when WithGradients

  // `block` is the particle's base block (BlockGrid::particleBlock()).
  void compute(const BlockGrid<D>& grid, const Vec<D>& x, int block) {
    AxisStencil<D, Kernel> ax;
    ax.compute(grid, x, block);
    const int NB = grid.nodesPerBlock();
    const double invDx = 1.0 / grid.lattice().dx;
    int s = 0;
    for (int k = 0; k < (D == 3 ? width : 1); ++k)
      for (int j = 0; j < width; ++j)
        for (int i = 0; i < width; ++i, ++s) {
          const int o[3] = {i, j, k};
          double wt = 1;
          int sh = 0, pl = 0;
          for (int a = 0; a < D; ++a) {
            wt *= ax.w[a][o[a]];
            offset[s][a] = ax.off[a][o[a]];
            sh |= ax.shift[a][o[a]];
            pl |= ax.place[a][o[a]];
          }
          weight[s] = wt;
          node[s] = ax.node(sh, pl, NB);
          if constexpr (WithGradients) {
            if constexpr (Kernel::mls) {
              gradient[s] = (Kernel::inverseD * wt * invDx * invDx) * offset[s];
            } else {
              for (int a = 0; a < D; ++a) {
                double g = ax.dw[a][o[a]] * invDx;
                for (int b = 0; b < D; ++b)
                  if (b != a) g *= ax.w[b][o[b]];
                gradient[s][a] = g;
              }
            }
          }
        }
  }
};

// Calls f(Kernel) with the B-spline type for a runtime order; the kernels below are compiled per order.
template <class F>
decltype(auto) withKernel(int order, F&& f) {
  switch (order) {
    case 1: return f(BSpline<1>{});
    case 3: return f(BSpline<3>{});
    default: return f(BSpline<2>{});
  }
}

}  // namespace caldera
