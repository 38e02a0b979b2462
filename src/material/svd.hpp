// Singular value decomposition F = U diag(sigma) V^T with U and V rotations (det = +1).
// When det F < 0 the smallest singular value carries the sign, so an inverted element is visible
// in sigma instead of being hidden in a reflection. Values are sorted: sigma_0 >= ... >= |sigma_{D-1}|.
#pragma once
#include <Eigen/SVD>
#include <cmath>

#include "core/types.hpp"

namespace caldera {

template <int D>
struct Svd {
  Mat<D> U;
  Vec<D> sigma;
  Mat<D> V;
};

namespace detail {

// Unit vector (cos a/2, sin a/2) for the angle a of the (unnormalised) vector (x, y), a in (-pi, pi].
// Uses whichever of the two equivalent forms avoids cancellation, so no trigonometric call is needed.
inline void halfAngle(double x, double y, double& c, double& s) {
  const double r = std::hypot(x, y);
  if (r == 0) {  // angle undefined: any choice reconstructs F, take 0
    c = 1, s = 0;
    return;
  }
  double cx, sy;
  if (x >= 0) {
    cx = r + x, sy = y;
  } else {
    const double sign = y >= 0 ? 1.0 : -1.0;
    cx = sign * y, sy = sign * (r - x);
  }
  const double n = std::hypot(cx, sy);
  c = cx / n, s = sy / n;
}

}  // namespace detail

// 2D: closed form. F = R(phi) diag(Q + R, Q - R) R(theta) with the angles from the symmetric and
// antisymmetric parts of F (Blinn's construction), evaluated with half-angle vectors.
inline Svd<2> svd(const Mat<2>& F) {
  const double E = 0.5 * (F(0, 0) + F(1, 1)), Fm = 0.5 * (F(0, 0) - F(1, 1));
  const double G = 0.5 * (F(1, 0) + F(0, 1)), H = 0.5 * (F(1, 0) - F(0, 1));
  const double Q = std::hypot(E, H), R = std::hypot(Fm, G);
  double c1, s1, c2, s2;
  detail::halfAngle(Fm, G, c1, s1);  // a1/2
  detail::halfAngle(E, H, c2, s2);   // a2/2
  const double cphi = c2 * c1 - s2 * s1, sphi = s2 * c1 + c2 * s1;  // phi = (a2 + a1)/2
  const double cth = c2 * c1 + s2 * s1, sth = s2 * c1 - c2 * s1;    // theta = (a2 - a1)/2
  Svd<2> out;
  out.U << cphi, -sphi, sphi, cphi;
  out.V << cth, sth, -sth, cth;  // V = R(theta)^T
  const double s0 = Q + R;
  // The small value from det/s0 rather than Q - R: no cancellation when F is nearly singular.
  const double det = std::fma(F(0, 0), F(1, 1), -F(0, 1) * F(1, 0));
  out.sigma << s0, s0 > 0 ? det / s0 : 0.0;
  return out;
}

// 3D: Eigen's two-sided Jacobi SVD (accurate for tiny singular values), then reflections removed.
inline Svd<3> svd(const Mat<3>& F) {
  Eigen::JacobiSVD<Mat<3>, Eigen::NoQRPreconditioner> jac(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Svd<3> out{jac.matrixU(), jac.singularValues(), jac.matrixV()};
  if (out.U.determinant() < 0) {
    out.U.col(2) *= -1;
    out.sigma(2) *= -1;
  }
  if (out.V.determinant() < 0) {
    out.V.col(2) *= -1;
    out.sigma(2) *= -1;
  }
  return out;
}

}  // namespace caldera
