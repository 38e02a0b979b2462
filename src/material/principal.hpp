// Every model as a function of the signed singular values sigma of F (isotropy): energy ψ per
// reference volume, principal Kirchhoff stress τ̂_i = sigma_i ∂ψ/∂sigma_i and the principal
// tangent ∂τ̂/∂h. The Hencky models go through h = log(henckyStretch(sigma)).
#pragma once
#include <cmath>

#include "material/hencky.hpp"

namespace caldera {

template <int D>
inline double principalEnergy(const Elasticity& e, const Vec<D>& sigma) {
  switch (e.model) {
    case Model::FixedCorotated: {
      const double J = sigma.prod(), dJ = J - 1;
      return e.mu * (sigma - Vec<D>::Ones()).squaredNorm() + 0.5 * e.lambda * dJ * dJ;
    }
    case Model::NeoHookean: {
      const Vec<D> s = henckyStretch<D>(sigma);
      const double logJ = s.array().log().sum();
      return 0.5 * e.mu * (s.squaredNorm() - D) - e.mu * logJ + 0.5 * e.lambda * logJ * logJ;
    }
    default:
      return henckyEnergy<D>(e, henckyStrain<D>(sigma));
  }
}

template <int D>
inline Vec<D> principalKirchhoff(const Elasticity& e, const Vec<D>& sigma) {
  switch (e.model) {
    case Model::FixedCorotated: {
      const double J = sigma.prod();
      return 2 * e.mu * (sigma - Vec<D>::Ones()).cwiseProduct(sigma) +
             Vec<D>::Constant(e.lambda * (J - 1) * J);
    }
    case Model::NeoHookean: {
      const Vec<D> s = henckyStretch<D>(sigma);
      const double logJ = s.array().log().sum();
      return e.mu * (s.array().square() - 1).matrix() + Vec<D>::Constant(e.lambda * logJ);
    }
    default:
      return henckyKirchhoff<D>(e, henckyStrain<D>(sigma));
  }
}

template <int D>
inline PrincipalTangent<D> principalTangent(const Elasticity& e, const Vec<D>& sigma) {
  switch (e.model) {
    case Model::FixedCorotated: {
      const double J = sigma.prod();
      return {2 * e.mu * (2 * sigma - Vec<D>::Ones()).cwiseProduct(sigma), e.lambda * (2 * J - 1) * J};
    }
    case Model::NeoHookean: {
      const Vec<D> s = henckyStretch<D>(sigma);
      return {2 * e.mu * s.array().square().matrix(), e.lambda};
    }
    case Model::StvkHencky:  // constant: no logarithms
      return henckyTangent<D>(e, Vec<D>::Zero());
    default:
      return henckyTangent<D>(e, henckyStrain<D>(sigma));
  }
}

}  // namespace caldera
