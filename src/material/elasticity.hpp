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
    return e.mu * (F * F.transpose() - Mat<D>::Identity()) + e.lambda * logJ * Mat<D>::Identity();
  }
  const Svd<D> s = svd(F);
  return s.U * principalKirchhoff<D>(e, s.sigma).asDiagonal() * s.U.transpose();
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
    // The root of the secular equation f(k) = 1 + c sum 1/(a_i - k) = 0 in (max a, max a + D c]:
    // f increases there, so a Newton iteration kept inside the bracket (bisection when it
    // leaves) converges in a few steps, far cheaper than the cubic's trigonometric closed form.
    double lo = t.diag.maxCoeff(), hi = lo + D * t.c, k = hi;
    for (int it = 0; it < 100 && hi - lo > 1e-15 * hi; ++it) {
      double f = 1, df = 0;
      for (int i = 0; i < D; ++i) {
        const double r = 1 / (t.diag(i) - k);
        f += t.c * r;
        df += t.c * r * r;
      }
      if (f == 0) return k;
      (f > 0 ? hi : lo) = k;
      const double next = k - f / df;
      k = next > lo && next < hi ? next : 0.5 * (lo + hi);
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
inline double waveSpeedFromSigma(const Elasticity& e, const Vec<D>& sigma, double rho0) {
  const double k = std::max(largestEigenvalue<D>(principalTangent<D>(e, sigma)),
                            kWaveSpeedFloor * (2 * e.mu + D * e.lambda));
  return std::sqrt(k / rho0);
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
                         : Mat<D>(s.U * principalKirchhoff<D>(e, s.sigma).asDiagonal() * s.U.transpose());
  return {tau, waveSpeedFromSigma<D>(e, s.sigma, rho0)};
}

template <int D>
inline ElasticResponse<D> elasticResponse(const Elasticity& e, const Mat<D>& F, double rho0) {
  return elasticResponse<D>(e, F, svd(F), rho0);
}

}  // namespace caldera
