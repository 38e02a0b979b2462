// The nodes a particle talks to: their local indices, weights N_i(x_p), offsets x_i - x_p and
// shape-function gradients (MLS for quadratic/cubic, exact for linear). P2G and G2P of every
// effect iterate over a Stencil, so the kernel is written once for all fields and dimensions.
#pragma once
#include "grid/block_grid.hpp"
#include "interp/bspline.hpp"

namespace caldera {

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
    const auto& lat = grid.lattice();
    // Per axis: weights, offsets, which neighbour block (0/+1) and the node's place in it.
    double w[D][width], dw[D][width], off[D][width];
    int shift[D][width], place[D][width];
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
    const int* neighbours = grid.neighbourTable(block);
    const int NB = grid.nodesPerBlock();
    const double invDx = 1.0 / lat.dx;
    int s = 0;
    for (int k = 0; k < (D == 3 ? width : 1); ++k)
      for (int j = 0; j < width; ++j)
        for (int i = 0; i < width; ++i, ++s) {
          const int o[3] = {i, j, k};
          double wt = 1;
          int sh = 0, pl = 0;
          for (int a = 0; a < D; ++a) {
            wt *= w[a][o[a]];
            offset[s][a] = off[a][o[a]];
            sh |= shift[a][o[a]];
            pl |= place[a][o[a]];
          }
          weight[s] = wt;
          node[s] = neighbours[sh] * NB + pl;
          if constexpr (WithGradients) {
            if constexpr (Kernel::mls) {
              gradient[s] = (Kernel::inverseD * wt * invDx * invDx) * offset[s];
            } else {
              for (int a = 0; a < D; ++a) {
                double g = dw[a][o[a]] * invDx;
                for (int b = 0; b < D; ++b)
                  if (b != a) g *= w[b][o[b]];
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
