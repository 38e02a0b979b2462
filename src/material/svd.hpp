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

// A diag(d) A^T, symmetric bit for bit (a Kirchhoff stress from its principal values and frame U,
// or F F^T): each entry below the diagonal is computed once.
template <int D>
inline Mat<D> symmetricProduct(const Mat<D>& A, const Vec<D>& d) {
  Mat<D> out;
  for (int j = 0; j < D; ++j)
    for (int i = j; i < D; ++i) {
      double sum = 0;
      for (int k = 0; k < D; ++k) sum += A(i, k) * d(k) * A(j, k);
      out(i, j) = out(j, i) = sum;
    }
  return out;
}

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

// The same rotation on lane l of W matrices at once ([row][column][lane]); lanes that are already
// orthogonal get c = 1, s = 0, which leaves them bitwise unchanged. Returns whether any lane rotated.
template <int D, int W, int p, int q>
inline bool orthogonaliseLanes(double (&B)[D][D][W], double (&V)[D][D][W]) {
  constexpr double eps = 2.3e-16;
  double c[W], s[W];
  int rotated = 0;
  for (int l = 0; l < W; ++l) {
    double a = 0, b = 0, g = 0;
    for (int i = 0; i < D; ++i) {
      a += B[i][p][l] * B[i][p][l];
      b += B[i][q][l] * B[i][q][l];
      g += B[i][p][l] * B[i][q][l];
    }
    const bool rotate = g * g > eps * eps * a * b;
    const double zeta = (b - a) / (2 * g), az = std::abs(zeta);
    const double t = (zeta >= 0 ? 1.0 : -1.0) / (az + (az < 1e150 ? std::sqrt(1 + zeta * zeta) : az));
    const double cl = 1 / std::sqrt(1 + t * t);
    c[l] = rotate ? cl : 1.0;
    s[l] = rotate ? cl * t : 0.0;
    rotated |= rotate;
  }
  for (int i = 0; i < D; ++i)
    for (int l = 0; l < W; ++l) {
      const double bp = B[i][p][l], bq = B[i][q][l];
      B[i][p][l] = c[l] * bp - s[l] * bq, B[i][q][l] = s[l] * bp + c[l] * bq;
      const double vp = V[i][p][l], vq = V[i][q][l];
      V[i][p][l] = c[l] * vp - s[l] * vq, V[i][q][l] = s[l] * vp + c[l] * vq;
    }
  return rotated;
}

// Sorts the columns of B = F V (orthogonal after the sweeps) and completes U; see svd().
template <int D>
inline Svd<D> fromOrthogonalColumns(const Mat<D>& B, const Mat<D>& V) {
  constexpr double eps = 2.3e-16;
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

}  // namespace detail

template <int D>
inline Svd<D> svd(const Mat<D>& F) {
  static_assert(D == 2 || D == 3, "svd: 2D or 3D");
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
  return detail::fromOrthogonalColumns<D>(B, V);
}

// W decompositions at once, the Jacobi sweeps vectorised across the matrices (AVX-512: 8 lanes of
// doubles). No warm start: in the simulation F is near a rotation times a near-isotropic stretch,
// so its columns start nearly orthogonal. Each matrix's result depends only on that matrix (a lane
// that has converged is left bitwise unchanged while the others sweep on), so a particle's
// decomposition does not depend on which particles share its batch, nor on the rank count.
template <int D, int W>
inline void svdLanes(const Mat<D>* F, Svd<D>* out) {
  static_assert(D == 2 || D == 3, "svd: 2D or 3D");
  alignas(64) double B[D][D][W], V[D][D][W];
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j)
      for (int l = 0; l < W; ++l) B[i][j][l] = F[l](i, j), V[i][j][l] = i == j;
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool rotated = detail::orthogonaliseLanes<D, W, 0, 1>(B, V);
    if constexpr (D == 3) {
      rotated |= detail::orthogonaliseLanes<D, W, 0, 2>(B, V);
      rotated |= detail::orthogonaliseLanes<D, W, 1, 2>(B, V);
    }
    if (!rotated) break;
  }
  // The finish of fromOrthogonalColumns, vectorised: sort the columns by norm (a compare-swap
  // network), det V = +1, U = normalised columns completed to a rotation. A lane with a zero or
  // rank-one F takes the scalar finish instead (its result still depends only on its own F).
  double norm[D][W];
  for (int j = 0; j < D; ++j)
    for (int l = 0; l < W; ++l) {
      double n = 0;
      for (int i = 0; i < D; ++i) n += B[i][j][l] * B[i][j][l];
      norm[j][l] = std::sqrt(n);
    }
  auto order = [&](int x, int y) {  // columns x < y: put the larger norm first
    for (int l = 0; l < W; ++l) {
      const bool swap = norm[y][l] > norm[x][l];
      const double nx = norm[x][l], ny = norm[y][l];
      norm[x][l] = swap ? ny : nx, norm[y][l] = swap ? nx : ny;
      for (int i = 0; i < D; ++i) {
        const double bx = B[i][x][l], by = B[i][y][l], vx = V[i][x][l], vy = V[i][y][l];
        B[i][x][l] = swap ? by : bx, B[i][y][l] = swap ? bx : by;
        V[i][x][l] = swap ? vy : vx, V[i][y][l] = swap ? vx : vy;
      }
    }
  };
  order(0, 1);
  if constexpr (D == 3) order(1, 2), order(0, 1);
  constexpr int L = D - 1;
  double U[D][D][W];
  int scalar[W];
  for (int l = 0; l < W; ++l) {
    double det;
    if constexpr (D == 2) {
      det = V[0][0][l] * V[1][1][l] - V[0][1][l] * V[1][0][l];
    } else {
      det = V[0][0][l] * (V[1][1][l] * V[2][2][l] - V[1][2][l] * V[2][1][l]) -
            V[0][1][l] * (V[1][0][l] * V[2][2][l] - V[1][2][l] * V[2][0][l]) +
            V[0][2][l] * (V[1][0][l] * V[2][1][l] - V[1][1][l] * V[2][0][l]);
    }
    const double sign = det < 0 ? -1.0 : 1.0;
    for (int i = 0; i < D; ++i) V[i][L][l] *= sign, B[i][L][l] *= sign;
    const double n0 = norm[0][l], inv0 = 1 / n0;
    for (int i = 0; i < D; ++i) U[i][0][l] = B[i][0][l] * inv0;
    out[l].sigma(0) = n0;
    if constexpr (D == 3) {
      double d = 0;
      for (int i = 0; i < D; ++i) d += U[i][0][l] * B[i][1][l];
      double u1[D], n1 = 0;
      for (int i = 0; i < D; ++i) u1[i] = B[i][1][l] - d * U[i][0][l], n1 += u1[i] * u1[i];
      n1 = std::sqrt(n1);
      scalar[l] = !(n0 > 0 && n1 > 1e-300 && n1 > 2.3e-16 * n0);
      const double inv1 = 1 / n1;
      for (int i = 0; i < D; ++i) U[i][1][l] = u1[i] * inv1;
      U[0][2][l] = U[1][0][l] * U[2][1][l] - U[2][0][l] * U[1][1][l];
      U[1][2][l] = U[2][0][l] * U[0][1][l] - U[0][0][l] * U[2][1][l];
      U[2][2][l] = U[0][0][l] * U[1][1][l] - U[1][0][l] * U[0][1][l];
      double s1 = 0;
      for (int i = 0; i < D; ++i) s1 += U[i][1][l] * B[i][1][l];
      out[l].sigma(1) = s1;
    } else {
      scalar[l] = !(n0 > 0);
      U[0][1][l] = -U[1][0][l], U[1][1][l] = U[0][0][l];
    }
    double sl = 0;
    for (int i = 0; i < D; ++i) sl += U[i][L][l] * B[i][L][l];
    out[l].sigma(L) = sl;  // signed: negative when det F < 0
  }
  for (int l = 0; l < W; ++l) {
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) out[l].U(i, j) = U[i][j][l], out[l].V(i, j) = V[i][j][l];
    if (scalar[l]) {
      Mat<D> Bl;
      for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j) Bl(i, j) = B[i][j][l];
      out[l] = detail::fromOrthogonalColumns<D>(Bl, out[l].V);
    }
  }
}


}  // namespace caldera
