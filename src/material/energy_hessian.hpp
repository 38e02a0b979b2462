// ψ, P = ∂ψ/∂F and H = ∂²ψ/∂F² of every elastic model, H optionally projected to its positive
// semi-definite part: the per-particle pieces of the implicit momentum solve (docs/physics.md §4).
//
// Isotropy (Teran, Sifakis, Irving, Fedkiw 2005): with F = U diag(σ) V^T and ψ_i = ∂ψ/∂σ_i,
// P = U diag(ψ_i) V^T, and in the basis of F-space made of
//   stretch  vec(u_k v_k^T)                          k = 0..D-1
//   flip     (vec(u_i v_j^T) + vec(u_j v_i^T))/√2    i < j
//   twist    (vec(u_i v_j^T) - vec(u_j v_i^T))/√2    i < j
// H is block diagonal: the D×D block A_ij = ∂²ψ/∂σ_i∂σ_j on the stretches, and the scalars
// a_ij = (ψ_i - ψ_j)/(σ_i - σ_j) on flip ij and b_ij = (ψ_i + ψ_j)/(σ_i + σ_j) on twist ij.
// The basis is orthonormal, so clamping each block's negative eigenvalues to 0 is exactly the
// PSD projection of H.
//
// Floor: the stretch-based models see σ_i <= 0 as kSigmaFloor (henckyStretch). ψ then does not
// depend on that σ_i, so its row and column of A are 0; P keeps firstPiola's ψ_i = τ̂_i/kSigmaFloor
// (the push back open), and the flip/twist scalars use those ψ_i with the signed σ, as the
// rotation of that P does. Fixed corotated has no floor (a polynomial in the signed σ).
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "material/elasticity.hpp"

namespace caldera {

// Acts on F vectorised column-major: Eigen::Map<Vec<D * D>>(F.data()).
template <int D>
using FMatrix = Eigen::Matrix<double, D * D, D * D>;

template <int D>
struct EnergyDerivatives {
  double psi;    // per reference volume
  Mat<D> P;      // ∂ψ/∂F
  FMatrix<D> H;  // ∂²ψ/∂F², PSD-projected if asked
};

namespace detail {

template <int D>
inline constexpr int kPairs = D * (D - 1) / 2;

// ψ in the singular-value frame: ψ_i, A = ∂²ψ/∂σ∂σ, and per pair i < j (order (0,1), (0,2), (1,2))
// the flip and twist eigenvalues.
template <int D>
struct PrincipalHessian {
  Vec<D> dpsi;
  Mat<D> A;
  Eigen::Matrix<double, kPairs<D>, 1> flip, twist;
};

// ∏_{k ≠ i, j} σ_k (1 in 2D).
template <int D>
inline double otherStretch(const Vec<D>& sigma, int i, int j) {
  if constexpr (D == 2) {
    return 1.0;
  } else {
    return sigma(3 - i - j);
  }
}

// (τ̂_i - τ̂_j)/(h_i - h_j) of a Hencky model, in closed form: finite and exact at h_i = h_j.
// τ̂_i - τ̂_j = g(h_i) - g(h_j) (the tr h part cancels), and g is 2μh or 4aμ m³.
inline double henckyStressSlope(const Elasticity& e, double hi, double hj) {
  switch (e.model) {
    case Model::StvkHencky:
      return 2 * e.mu;
    case Model::Quartic:
      return 4 * kQuarticA * e.mu * (hi * hi + hi * hj + hj * hj);
    case Model::UnilateralQuartic: {
      // m_i³ - m_j³ = (m_i² + m_i m_j + m_j²)(m_i - m_j) with m = min(h, 0); (m_i - m_j)/(h_i - h_j)
      // is 1 when both compress, and divides without cancellation when h_i, h_j straddle 0 (the
      // first factor is 0 when both stretch).
      const double mi = std::min(hi, 0.0), mj = std::min(hj, 0.0);
      const double w = (hi > 0) == (hj > 0) ? 1.0 : (mi - mj) / (hi - hj);
      return 4 * kQuarticA * e.mu * (mi * mi + mi * mj + mj * mj) * w;
    }
    default:
      return 0;
  }
}

// log(r)/(r - 1) with r = σ_i/σ_j > 0, i.e. (h_i - h_j)/(σ_i/σ_j - 1); 1 at r = 1, no cancellation
// near it (log1p of the exactly computed gap).
inline double logRatioSlope(double si, double sj) {
  const double x = (si - sj) / sj;
  return x == 0 ? 1.0 : std::log1p(x) / x;
}

template <int D>
inline PrincipalHessian<D> fixedCorotatedHessian(const Elasticity& e, const Vec<D>& sigma) {
  PrincipalHessian<D> p;
  const double J = sigma.prod(), dJ = J - 1;
  Vec<D> cof;  // ∂J/∂σ_i = ∏_{k≠i} σ_k, without dividing by a σ_i that may be 0
  for (int i = 0; i < D; ++i) {
    cof(i) = 1;
    for (int k = 0; k < D; ++k)
      if (k != i) cof(i) *= sigma(k);
  }
  p.dpsi = 2 * e.mu * (sigma - Vec<D>::Ones()) + e.lambda * dJ * cof;
  p.A = e.lambda * cof * cof.transpose();
  p.A.diagonal().array() += 2 * e.mu;
  for (int i = 0, q = 0; i < D; ++i)
    for (int j = i + 1; j < D; ++j, ++q) {
      const double r = otherStretch<D>(sigma, i, j);
      p.A(i, j) += e.lambda * dJ * r, p.A(j, i) = p.A(i, j);
      p.flip(q) = 2 * e.mu - e.lambda * dJ * r;  // (ψ_i - ψ_j)/(σ_i - σ_j), exactly
    }
  return p;
}

// Neo-Hookean and the Hencky models: ψ_i = τ̂_i/σ_i, ∂²ψ/∂σ_i∂σ_j = (T_ij - δ_ij τ̂_i)/(σ_i σ_j),
// T = ∂τ̂/∂h, all at the floored stretch s = henckyStretch(σ).
template <int D>
inline PrincipalHessian<D> stretchModelHessian(const Elasticity& e, const Vec<D>& sigma) {
  PrincipalHessian<D> p;
  const Vec<D> s = henckyStretch<D>(sigma);
  const bool neo = e.model == Model::NeoHookean;
  const Vec<D> h = neo ? Vec<D>::Zero() : henckyStrain<D>(sigma);
  const Vec<D> tau = neo ? principalKirchhoff<D>(e, sigma) : henckyKirchhoff<D>(e, h);
  const PrincipalTangent<D> T = neo ? principalTangent<D>(e, sigma) : henckyTangent<D>(e, h);
  p.dpsi = tau.cwiseQuotient(s);
  p.A = T.matrix();
  p.A.diagonal() -= tau;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) p.A(i, j) = sigma(i) > 0 && sigma(j) > 0 ? p.A(i, j) / (s(i) * s(j)) : 0.0;
  for (int i = 0, q = 0; i < D; ++i)
    for (int j = i + 1; j < D; ++j, ++q) {
      if (sigma(i) > 0 && sigma(j) > 0) {
        // (ψ_i - ψ_j)/(σ_i - σ_j) = (S_ij - τ̂_j)/(σ_i σ_j) with S_ij = (τ̂_i - τ̂_j)/(σ_i/σ_j - 1),
        // which has a closed form: no division by σ_i - σ_j.
        const double S = neo ? e.mu * sigma(j) * (sigma(i) + sigma(j))
                             : henckyStressSlope(e, h(i), h(j)) * logRatioSlope(sigma(i), sigma(j));
        p.flip(q) = (S - tau(j)) / (sigma(i) * sigma(j));
      } else {
        // A floored σ: σ_i - σ_j >= σ_i > 0, or both are 0 (then ψ_i = ψ_j).
        const double gap = sigma(i) - sigma(j);
        p.flip(q) = gap != 0 ? (p.dpsi(i) - p.dpsi(j)) / gap : 0.0;
      }
    }
  return p;
}

template <int D>
inline PrincipalHessian<D> principalHessian(const Elasticity& e, const Vec<D>& sigma) {
  PrincipalHessian<D> p =
      e.model == Model::FixedCorotated ? fixedCorotatedHessian<D>(e, sigma) : stretchModelHessian<D>(e, sigma);
  // σ_i >= |σ_j| for i < j, so σ_i + σ_j >= 0; it is 0 only for an element folded flat
  // (σ_j = -σ_i), where the twist stiffness is genuinely unbounded: keep it finite.
  for (int i = 0, q = 0; i < D; ++i)
    for (int j = i + 1; j < D; ++j, ++q)
      p.twist(q) = (p.dpsi(i) + p.dpsi(j)) / std::max(sigma(i) + sigma(j), kSigmaFloor);
  return p;
}

// A minus its negative spectral part; left unchanged when positive definite (a Cholesky factor
// exists: the common case, and cheap). Not computeDirect: its closed-form 3×3 eigenvalues are off
// by ~1e-8 ‖A‖ at repeated eigenvalues (e.g. the zero rows of floored stretches).
template <int D>
inline void projectPsd(Mat<D>& A) {
  if (Eigen::LLT<Mat<D>>(A).info() == Eigen::Success) return;
  const Eigen::SelfAdjointEigenSolver<Mat<D>> eig(A);
  const Vec<D>& lam = eig.eigenvalues();
  for (int k = 0; k < D && lam(k) < 0; ++k)
    A -= lam(k) * eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
}

}  // namespace detail

// project = true: every block of ∂²ψ/∂F² in the singular-value frame clamped to its PSD part.
template <int D>
inline EnergyDerivatives<D> energyDerivatives(const Elasticity& e, const Mat<D>& F, bool project = true) {
  constexpr int N = D * D, Q = detail::kPairs<D>;
  const Svd<D> s = svd(F);
  detail::PrincipalHessian<D> p = detail::principalHessian<D>(e, s.sigma);
  if (project) {
    detail::projectPsd<D>(p.A);
    p.flip = p.flip.cwiseMax(0.0);
    p.twist = p.twist.cwiseMax(0.0);
  }
  // vec(u_i v_j^T)
  auto mode = [&](int i, int j) {
    Vec<N> m;
    for (int c = 0; c < D; ++c) m.template segment<D>(D * c) = s.U.col(i) * s.V(c, j);
    return m;
  };
  Eigen::Matrix<double, N, D> stretch;
  for (int k = 0; k < D; ++k) stretch.col(k) = mode(k, k);
  // flip and twist modes without the 1/√2, their eigenvalues halved instead
  Eigen::Matrix<double, N, 2 * Q> pair;
  Eigen::Matrix<double, 2 * Q, 1> half;
  for (int i = 0, q = 0; i < D; ++i)
    for (int j = i + 1; j < D; ++j, ++q) {
      const Vec<N> mij = mode(i, j), mji = mode(j, i);
      pair.col(2 * q) = mij + mji, half(2 * q) = 0.5 * p.flip(q);
      pair.col(2 * q + 1) = mij - mji, half(2 * q + 1) = 0.5 * p.twist(q);
    }
  EnergyDerivatives<D> out;
  out.psi = principalEnergy<D>(e, s.sigma);
  out.P = s.U * p.dpsi.asDiagonal() * s.V.transpose();
  const Eigen::Matrix<double, N, D> stretchA = stretch * p.A;
  out.H.noalias() = stretchA * stretch.transpose();
  const Eigen::Matrix<double, N, 2 * Q> pairHalf = pair * half.asDiagonal();
  out.H.noalias() += pairHalf * pair.transpose();
  return out;
}

// dP = H : dF.
template <int D>
inline Mat<D> hessianProduct(const FMatrix<D>& H, const Mat<D>& dF) {
  Mat<D> dP;
  Eigen::Map<Vec<D * D>>(dP.data()) = H * Eigen::Map<const Vec<D * D>>(dF.data());
  return dP;
}

}  // namespace caldera
