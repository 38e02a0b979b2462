// B-spline kernels and the particle stencil (spec section 0), for the linear, quadratic and cubic
// orders in 1D (BSpline::weights) and 2D/3D (Stencil on a BlockGrid), at random positions:
//   - partition of unity  sum N_i = 1;
//   - linear reproduction sum N_i x_i = x_p (with x_i the node's position as the grid knows it,
//     so the stencil's node indices across block boundaries are checked as well);
//   - sum N_i (x_i - x_p)(x_i - x_p)^T = D_p = dx^2/4 I (quadratic), dx^2/3 I (cubic): what makes
//     the MLS gradient D_p^-1 N_i (x_i - x_p) consistent;
//   - gradients: sum grad Phi_i = 0 and sum grad Phi_i x_i^T = I (MLS for quadratic/cubic, the
//     exact hat gradients for linear);
//   - dw of BSpline::weights equals a central finite difference of w; for linear the stencil
//     gradient is the finite difference of the tensor-product weight.
#include "grid/block_grid.hpp"
#include "transfer/stencil.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <random>
#include <vector>

namespace caldera {
namespace {

template <int Order>
void check1D() {
  using K = BSpline<Order>;
  std::mt19937_64 rng(11 + Order);
  std::uniform_real_distribution<double> U(3.0, 40.0);
  for (int t = 0; t < 2000; ++t) {
    const double xg = U(rng);
    double w[K::width], dw[K::width];
    const int base = K::weights(xg, w, dw);
    double sum = 0, first = 0, second = 0, dsum = 0, dfirst = 0;
    for (int i = 0; i < K::width; ++i) {
      EXPECT_GE(w[i], -1e-15) << "order " << Order << " xg " << xg;
      sum += w[i];
      first += w[i] * (base + i);
      second += w[i] * (base + i - xg) * (base + i - xg);
      dsum += dw[i];
      dfirst += dw[i] * (base + i);
    }
    EXPECT_NEAR(sum, 1.0, 1e-14) << "order " << Order;
    EXPECT_NEAR(first, xg, 1e-12) << "order " << Order;
    if (Order == 2) { EXPECT_NEAR(second, 0.25, 1e-13); }
    if (Order == 3) { EXPECT_NEAR(second, 1.0 / 3.0, 1e-13); }
    EXPECT_NEAR(dsum, 0.0, 1e-13) << "order " << Order;
    EXPECT_NEAR(dfirst, 1.0, 1e-13) << "order " << Order;
    // The stencil must cover the support: the node left of base and right of base+width-1 are at
    // distance >= the support radius (1, 1.5, 2 grid cells).
    const double radius = 0.5 * (Order + 1);
    EXPECT_GE(xg - (base - 1), radius - 1e-12);
    EXPECT_GE((base + K::width) - xg, radius - 1e-12);
    // dw = dw/dxg, central difference with the same base node (stay inside the cell).
    const double h = 1e-6;
    double wp[K::width], wm[K::width], scratch[K::width];
    if (K::weights(xg + h, wp, scratch) != base || K::weights(xg - h, wm, scratch) != base) continue;
    for (int i = 0; i < K::width; ++i) EXPECT_NEAR(dw[i], (wp[i] - wm[i]) / (2 * h), 1e-8) << "order " << Order;
  }
}

TEST(Kernels, OneDimensional) {
  check1D<1>();
  check1D<2>();
  check1D<3>();
}

// The weights are continuous across the cell boundaries where the base node changes.
template <int Order>
void checkContinuity() {
  using K = BSpline<Order>;
  const double shift = Order == 1 ? 0.0 : Order == 2 ? 0.5 : 0.0;  // where floor(xg - offset) jumps
  for (int c = 5; c < 9; ++c) {
    const double at = c + shift;
    double wl[K::width], wr[K::width], dw[K::width];
    const int bl = K::weights(at - 1e-12, wl, dw);
    const int br = K::weights(at + 1e-12, wr, dw);
    ASSERT_EQ(br, bl + 1);
    // node bl+i on the left is node br+i-1 on the right
    for (int i = 0; i < K::width; ++i) {
      const double left = wl[i];
      const double right = i >= 1 ? wr[i - 1] : 0.0;
      EXPECT_NEAR(left, right, 1e-10) << "order " << Order << " node " << i;
    }
    EXPECT_NEAR(wr[K::width - 1], 0.0, 1e-10);
  }
}

TEST(Kernels, ContinuousAcrossCells) {
  checkContinuity<1>();
  checkContinuity<2>();
  checkContinuity<3>();
}

template <int D, int Order>
void checkStencil() {
  using K = BSpline<Order>;
  const double dx = 0.037;
  Vec<D> lo, hi;
  for (int a = 0; a < D; ++a) {
    lo[a] = -0.3 + 0.1 * a;
    hi[a] = lo[a] + 40 * dx;
  }
  const BlockLattice<D> lattice(lo, hi, dx, 4);
  BlockGrid<D> grid(PETSC_COMM_SELF, lattice);
  std::mt19937_64 rng(100 * D + Order);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Vec<D>> x(400);
  for (auto& p : x)
    for (int a = 0; a < D; ++a) p[a] = lo[a] + (3 + 30 * U(rng)) * dx;
  grid.activate(x.data(), x.size(), K::width, Partition(1));
  Stencil<D, K> st;
  const double Dp = Order == 2 ? dx * dx / 4 : dx * dx / 3;
  for (std::size_t p = 0; p < x.size(); ++p) {
    st.compute(grid, x[p], grid.particleBlock()[p]);
    double sum = 0;
    Vec<D> xsum = Vec<D>::Zero(), gsum = Vec<D>::Zero();
    Mat<D> second = Mat<D>::Zero(), gx = Mat<D>::Zero();
    for (int s = 0; s < st.size; ++s) {
      ASSERT_GE(st.node[s], 0);
      ASSERT_LT(static_cast<std::size_t>(st.node[s]), grid.localNodes());
      const Vec<D> xi = grid.nodePosition(st.node[s]);
      ASSERT_LT((xi - (x[p] + st.offset[s])).norm(), 1e-12) << "stencil node is not at x_p + offset";
      sum += st.weight[s];
      xsum += st.weight[s] * xi;
      second += st.weight[s] * st.offset[s] * st.offset[s].transpose();
      gsum += st.gradient[s];
      gx += st.gradient[s] * xi.transpose();
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);
    EXPECT_LT((xsum - x[p]).norm(), 1e-14 * 10) << "linear reproduction";
    if (Order > 1) { EXPECT_LT((second - Dp * Mat<D>::Identity()).norm(), 1e-15) << "D_p"; }
    EXPECT_LT(gsum.norm() * dx, 1e-13) << "sum grad Phi";
    EXPECT_LT((gx - Mat<D>::Identity()).norm(), 1e-12) << "sum grad Phi x^T";
  }
  // Nodes are distinct within a stencil.
  st.compute(grid, x[0], grid.particleBlock()[0]);
  std::vector<int> nodes(st.node, st.node + st.size);
  std::sort(nodes.begin(), nodes.end());
  EXPECT_TRUE(std::adjacent_find(nodes.begin(), nodes.end()) == nodes.end());

  if constexpr (Order == 1) {
    // Linear: the stencil gradient is the exact gradient of the tensor-product weight.
    const double h = 1e-7 * dx;
    for (std::size_t p = 0; p < 50; ++p) {
      st.compute(grid, x[p], grid.particleBlock()[p]);
      for (int a = 0; a < D; ++a) {
        Stencil<D, K> plus, minus;
        Vec<D> xp = x[p], xm = x[p];
        xp[a] += h;
        xm[a] -= h;
        plus.compute(grid, xp, grid.particleBlock()[p]);
        minus.compute(grid, xm, grid.particleBlock()[p]);
        for (int s = 0; s < st.size; ++s) {
          ASSERT_EQ(plus.node[s], st.node[s]);
          ASSERT_EQ(minus.node[s], st.node[s]);
          EXPECT_NEAR(st.gradient[s][a], (plus.weight[s] - minus.weight[s]) / (2 * h), 1e-6 / dx);
        }
      }
    }
  }
}

TEST(Kernels, Stencil2D) {
  checkStencil<2, 1>();
  checkStencil<2, 2>();
  checkStencil<2, 3>();
}

TEST(Kernels, Stencil3D) {
  checkStencil<3, 1>();
  checkStencil<3, 2>();
  checkStencil<3, 3>();
}

// withKernel dispatches the runtime order to the right B-spline.
TEST(Kernels, WithKernelDispatch) {
  EXPECT_EQ(withKernel(1, [](auto k) { return decltype(k)::width; }), 2);
  EXPECT_EQ(withKernel(2, [](auto k) { return decltype(k)::width; }), 3);
  EXPECT_EQ(withKernel(3, [](auto k) { return decltype(k)::width; }), 4);
}

}  // namespace
}  // namespace caldera
