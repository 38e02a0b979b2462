// B-spline kernels along one axis, in grid units (positions divided by dx).
// Order 1 (linear, 2 nodes), 2 (quadratic, 3 nodes, the default), 3 (cubic, 4 nodes).
// For quadratic and cubic B-splines the MLS gradient is D_p^-1 N_i (x_i - x_p) with
// D_p = dx^2/4 (quadratic) or dx^2/3 (cubic); linear B-splines use the exact hat gradient.
#pragma once
#include <cmath>

namespace caldera {

template <int Order> struct BSpline;

template <> struct BSpline<1> {
  static constexpr int width = 2;
  static constexpr bool mls = false;
  static constexpr double inverseD = 0;  // unused: exact gradients
  // Fills w and dw/dxg for the nodes base .. base+1; returns base.
  static int weights(double xg, double* w, double* dw) {
    const int base = static_cast<int>(std::floor(xg));
    const double fx = xg - base;
    w[0] = 1 - fx;  w[1] = fx;
    dw[0] = -1;     dw[1] = 1;
    return base;
  }
};

template <> struct BSpline<2> {
  static constexpr int width = 3;
  static constexpr bool mls = true;
  static constexpr double inverseD = 4;  // D_p^-1 = 4/dx^2
  static int weights(double xg, double* w, double* dw) {
    const int base = static_cast<int>(std::floor(xg - 0.5));
    const double fx = xg - base;  // in [0.5, 1.5)
    w[0] = 0.5 * (1.5 - fx) * (1.5 - fx);
    w[1] = 0.75 - (fx - 1) * (fx - 1);
    w[2] = 0.5 * (fx - 0.5) * (fx - 0.5);
    dw[0] = fx - 1.5;  dw[1] = -2 * (fx - 1);  dw[2] = fx - 0.5;
    return base;
  }
};

template <> struct BSpline<3> {
  static constexpr int width = 4;
  static constexpr bool mls = true;
  static constexpr double inverseD = 3;  // D_p^-1 = 3/dx^2
  static int weights(double xg, double* w, double* dw) {
    const int base = static_cast<int>(std::floor(xg - 1));
    const double fx = xg - base;  // in [1, 2): distances to the nodes are fx, fx-1, 1-(fx-1), 2-(fx-1)
    const double t = fx - 1;      // in [0, 1)
    const double s = 1 - t;
    w[0] = s * s * s / 6;
    w[1] = 0.5 * t * t * t - t * t + 2.0 / 3;
    w[2] = 0.5 * s * s * s - s * s + 2.0 / 3;
    w[3] = t * t * t / 6;
    dw[0] = -0.5 * s * s;
    dw[1] = 1.5 * t * t - 2 * t;
    dw[2] = -(1.5 * s * s - 2 * s);
    dw[3] = 0.5 * t * t;
    return base;
  }
};

}  // namespace caldera
