// The nodes a particle talks to: their local indices, weights N_i(x_p), offsets x_i - x_p and
// shape-function gradients (MLS for quadratic/cubic, exact for linear). P2G and G2P of every
// effect iterate over a Stencil, so the kernel is written once for all fields and dimensions.
#pragma once
#include "grid/block_grid.hpp"
#include "interp/bspline.hpp"

namespace caldera {

template <int D, class Kernel>
struct Stencil {
  static constexpr int width = Kernel::width;
  static constexpr int size = D == 2 ? width * width : width * width * width;
  int node[size];
  double weight[size];
  Vec<D> offset[size];    // x_i - x_p
  Vec<D> gradient[size];  // grad Phi_i(x_p)

  // `block` is the particle's base block (BlockGrid::particleBlock()).
  void compute(const BlockGrid<D>& grid, const Vec<D>& x, int block) {
    const auto& lat = grid.lattice();
    double w[D][width], dw[D][width];
    IVec<D> base;
    Vec<D> frac;
    for (int a = 0; a < D; ++a) {
      const double xg = (x[a] - lat.lower[a]) / lat.dx;
      base[a] = Kernel::weights(xg, w[a], dw[a]);
      frac[a] = xg - base[a];
    }
    const double invDx = 1.0 / lat.dx;
    int s = 0;
    IVec<D> o;
    for (int k = 0; k < (D == 3 ? width : 1); ++k)
      for (int j = 0; j < width; ++j)
        for (int i = 0; i < width; ++i, ++s) {
          o[0] = i;
          o[1] = j;
          if constexpr (D == 3) o[2] = k;
          double wt = 1;
          for (int a = 0; a < D; ++a) {
            wt *= w[a][o[a]];
            offset[s][a] = (o[a] - frac[a]) * lat.dx;
          }
          weight[s] = wt;
          node[s] = grid.localNode(block, base, o);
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
