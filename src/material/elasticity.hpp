// Elastic response of F for every model: Kirchhoff stress τ = U diag(τ̂) U^T, first Piola
// P = U diag(τ̂/f̂) V^T, energy per reference volume, and the wave speed of the current state.
#pragma once
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "material/principal.hpp"
#include "material/svd.hpp"

namespace caldera {

// τ = P F^T. Neo-Hookean needs no SVD: τ = μ(F F^T - I) + λ log J I.
template <int D>
inline Mat<D> kirchhoff(const Elasticity& e, const Mat<D>& F) {
  if (e.model == Model::NeoHookean) {
    const double logJ = std::log(std::max(F.determinant(), kSigmaFloor));
    return e.mu * (symmetricProduct<D>(F, Vec<D>::Ones()) - Mat<D>::Identity()) + e.lambda * logJ * Mat<D>::Identity();
  }
  const Svd<D> s = svd(F);
  return symmetricProduct<D>(s.U, principalKirchhoff<D>(e, s.sigma));
}

template <int D>
inline Mat<D> firstPiola(const Elasticity& e, const Mat<D>& F) {
  const Svd<D> s = svd(F);
  const Vec<D> sig = e.model == Model::FixedCorotated ? s.sigma : henckyStretch<D>(s.sigma);
  const Vec<D> tau = principalKirchhoff<D>(e, s.sigma);
  return s.U * tau.cwiseQuotient(sig).asDiagonal() * s.V.transpose();
}

template <int D>
inline double energyDensity(const Elasticity& e, const Mat<D>& F) {
  return principalEnergy<D>(e, svd(F).sigma);
}

// Largest eigenvalue of diag(a) + c 1 1^T.
template <int D>
inline double largestEigenvalue(const PrincipalTangent<D>& t) {
  if (t.c == 0) return t.diag.maxCoeff();
  if (t.diag.minCoeff() == t.diag.maxCoeff()) return t.diag(0) + D * t.c;  // a I + c 1 1^T (stvk_hencky)
  if constexpr (D == 2) {
    const double mean = 0.5 * (t.diag(0) + t.diag(1)) + t.c, half = 0.5 * (t.diag(0) - t.diag(1));
    return mean + std::hypot(half, t.c);
  } else if (t.c > 0) {
    // The largest root of the characteristic cubic q(k) = prod (k - a_i) - c sum_{i<j} (k - a_i)(k - a_j).
    // q is increasing and convex right of that root, so Newton from the bound max a + D c comes
    // down to it monotonically and quadratically (<= 9 steps; the secular equation's Newton from
    // the pole side crept along for up to 100). It stops when round-off stalls the descent or
    // a step below 1e-9 k was taken: the error left is of order (1e-9)^2 k.
    double k = t.diag.maxCoeff() + D * t.c;
    for (int it = 0; it < 100; ++it) {
      const Eigen::Array3d r = k - t.diag.array();
      const double pairs = r[1] * r[2] + r[0] * r[2] + r[0] * r[1];
      const double q = r[0] * r[1] * r[2] - t.c * pairs, dq = pairs - 2 * t.c * r.sum();
      const double next = k - q / dq;
      if (!(next < k)) break;
      const bool converged = k - next <= 1e-9 * k;
      k = next;
      if (converged) break;
    }
    return k;
  } else {
    Eigen::SelfAdjointEigenSolver<Mat<D>> eig;
    eig.computeDirect(t.matrix(), Eigen::EigenvaluesOnly);
    return eig.eigenvalues()(D - 1);
  }
}

// k_max >= kWaveSpeedFloor (2μ + dλ): the quartic tangents vanish at zero strain (and the
// unilateral one in tension), which would give c = 0 and an unbounded dt. The floor is 1% of the
// small-strain P-wave modulus of stvk_hencky, i.e. c >= 0.1 of its wave speed.
inline constexpr double kWaveSpeedFloor = 1e-2;

// c = sqrt(k_max / ρ0), k_max the largest eigenvalue of ∂τ̂/∂h at the current F; ρ0 the reference
// density (τ is per reference volume).
template <int D>
inline double waveSpeedOfTangent(const Elasticity& e, const PrincipalTangent<D>& t, double rho0) {
  const double k = std::max(largestEigenvalue<D>(t), kWaveSpeedFloor * (2 * e.mu + D * e.lambda));
  return std::sqrt(k / rho0);
}

template <int D>
inline double waveSpeedFromSigma(const Elasticity& e, const Vec<D>& sigma, double rho0) {
  return waveSpeedOfTangent<D>(e, principalTangent<D>(e, sigma), rho0);
}

// The same for a Hencky model from its principal Hencky strain h (the return mapping has it: no
// logarithms of the singular values).
template <int D>
inline double waveSpeedFromStrain(const Elasticity& e, const Vec<D>& h, double rho0) {
  return waveSpeedOfTangent<D>(e, henckyTangent<D>(e, h), rho0);
}

template <int D>
inline double waveSpeed(const Elasticity& e, const Mat<D>& F, double rho0) {
  return waveSpeedFromSigma<D>(e, svd(F).sigma, rho0);
}

// τ and c from one SVD: what the stress update of a non-plastic material needs per particle.
template <int D>
struct ElasticResponse {
  Mat<D> tau;
  double wave_speed;
};

// s: the SVD of F.
template <int D>
inline ElasticResponse<D> elasticResponse(const Elasticity& e, const Mat<D>& F, const Svd<D>& s, double rho0) {
  const Mat<D> tau = e.model == Model::NeoHookean  // exact zero at F = I, like kirchhoff()
                         ? kirchhoff<D>(e, F)
                         : symmetricProduct<D>(s.U, principalKirchhoff<D>(e, s.sigma));
  return {tau, waveSpeedFromSigma<D>(e, s.sigma, rho0)};
}

template <int D>
inline ElasticResponse<D> elasticResponse(const Elasticity& e, const Mat<D>& F, double rho0) {
  return elasticResponse<D>(e, F, svd(F), rho0);
}

}  // namespace caldera
