// Singular value decomposition F = U diag(sigma) V^T with U and V rotations (det = +1).
// When det F < 0 the smallest singular value carries the sign, so an inverted element is visible
// in sigma instead of being hidden in a reflection. Order: sigma_0 >= ... >= |sigma_{D-1}| >= 0 up
// to round-off.
//
// One code for 2D and 3D: one-sided (Hestenes) Jacobi. Plane rotations V applied from the right
// make the columns of B = F V orthogonal; then sigma_i = |b_i| and u_i = b_i / sigma_i. It never
// forms F^T F, so small singular values keep their accuracy (to ~eps·sigma_max, as F's own
// rounding allows), and equal singular values need no special case (nothing to rotate). The last
// column of U is completed as a rotation (perpendicular in 2D, cross product in 3D), which makes
// U orthonormal even when the smallest b_i is tiny or zero and gives the signed sigma_{D-1}.
// In 2D one rotation orthogonalises exactly; in 3D a warm start leaves 1-2 sweeps.
#pragma once
#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/types.hpp"

namespace caldera {

template <int D>
struct Svd {
  Mat<D> U;
  Vec<D> sigma;
  Mat<D> V;
};

namespace detail {

// One Jacobi rotation on columns p, q of B (and V) that makes them orthogonal. Returns whether it
// rotated. Compile-time p, q so the whole sweep unrolls.
template <int D, int p, int q>
inline bool orthogonalise(Mat<D>& B, Mat<D>& V) {
  constexpr double eps = 2.3e-16;
  const double a = B.col(p).squaredNorm(), b = B.col(q).squaredNorm(), g = B.col(p).dot(B.col(q));
  if (!(g * g > eps * eps * a * b)) return false;  // already orthogonal (or a zero column)
  // Rotation angle θ with cot 2θ = ζ; t = tan θ, the smaller root, for stability.
  const double zeta = (b - a) / (2 * g), az = std::abs(zeta);
  const double t = (zeta >= 0 ? 1.0 : -1.0) / (az + (az < 1e150 ? std::sqrt(1 + zeta * zeta) : az));
  const double c = 1 / std::sqrt(1 + t * t), s = c * t;
  for (int i = 0; i < D; ++i) {
    const double bp = B(i, p), bq = B(i, q);
    B(i, p) = c * bp - s * bq, B(i, q) = s * bp + c * bq;
    const double vp = V(i, p), vq = V(i, q);
    V(i, p) = c * vp - s * vq, V(i, q) = s * vp + c * vq;
  }
  return true;
}

}  // namespace detail

template <int D>
inline Svd<D> svd(const Mat<D>& F) {
  static_assert(D == 2 || D == 3, "svd: 2D or 3D");
  constexpr double eps = 2.3e-16;
  Mat<D> B = F, V = Mat<D>::Identity();
  if constexpr (D == 3) {
    // Warm start: the closed-form eigenvectors of F^T F (inaccurate for close or tiny singular
    // values, hence only a start), made an exact rotation, leave 1-2 Jacobi sweeps instead of ~4.
    // Measured 30% faster on random F; accuracy comes from the sweeps, not from this.
    Eigen::SelfAdjointEigenSolver<Mat<3>> eig;
    eig.computeDirect(F.transpose() * F);
    Mat<3> W = eig.eigenvectors();
    W.col(0).normalize();
    W.col(1) -= W.col(0).dot(W.col(1)) * W.col(0);
    W.col(1).normalize();
    W.col(2) = W.col(0).cross(W.col(1));
    if (W.allFinite()) V = W, B = F * W;
  }
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool rotated = detail::orthogonalise<D, 0, 1>(B, V);
    if constexpr (D == 3) {
      rotated |= detail::orthogonalise<D, 0, 2>(B, V);
      rotated |= detail::orthogonalise<D, 1, 2>(B, V);
    }
    if (!rotated) break;
  }
  // Sort by column norm, descending; keep det V = +1.
  Vec<D> norm;
  for (int i = 0; i < D; ++i) norm(i) = B.col(i).norm();
  int order[D];
  for (int i = 0; i < D; ++i) order[i] = i;
  std::sort(order, order + D, [&](int x, int y) { return norm(x) > norm(y); });
  Svd<D> out;
  Mat<D> Bs;
  for (int i = 0; i < D; ++i) Bs.col(i) = B.col(order[i]), out.V.col(i) = V.col(order[i]);
  if (out.V.determinant() < 0) out.V.col(D - 1) *= -1, Bs.col(D - 1) *= -1;
  // U: normalised columns, completed to a rotation.
  const double n0 = norm(order[0]);
  if (n0 == 0) return {Mat<D>::Identity(), Vec<D>::Zero(), Mat<D>::Identity()};  // F = 0
  out.U.col(0) = Bs.col(0) / n0;
  out.sigma(0) = n0;
  if constexpr (D == 3) {
    Vec<3> u1 = Bs.col(1) - out.U.col(0).dot(Bs.col(1)) * out.U.col(0);
    double n1 = u1.norm();
    if (!(n1 > 1e-300 && n1 > eps * n0)) {  // rank one: any unit vector perpendicular to u0
      const Vec<3> u0 = out.U.col(0);
      const int axis = std::abs(u0(0)) < std::abs(u0(1)) ? (std::abs(u0(0)) < std::abs(u0(2)) ? 0 : 2)
                                                           : (std::abs(u0(1)) < std::abs(u0(2)) ? 1 : 2);
      u1 = u0.cross(Vec<3>::Unit(axis));
      n1 = u1.norm();
    }
    out.U.col(1) = u1 / n1;
    out.U.col(2) = out.U.col(0).cross(out.U.col(1));
    out.sigma(1) = out.U.col(1).dot(Bs.col(1));
  } else {
    out.U.col(1) = Vec<2>(-out.U(1, 0), out.U(0, 0));
  }
  out.sigma(D - 1) = out.U.col(D - 1).dot(Bs.col(D - 1));  // signed: negative when det F < 0
  return out;
}

}  // namespace caldera
