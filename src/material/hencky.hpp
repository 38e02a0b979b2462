// The three Hencky energies of spec §2.1 as functions of the principal Hencky strains h = log f̂:
// energy ψ(h), principal Kirchhoff stress τ̂ = ∂ψ/∂h and principal tangent ∂τ̂/∂h.
// Each is homogeneous in h (degree 2 for stvk_hencky, 4 for the quartic ones), which the return
// mapping uses to work in a scale-free form.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/types.hpp"
#include "material/model.hpp"

namespace caldera {

// ∂τ̂_i/∂h_j = diag_i δ_ij + c: every isotropic model here has this diagonal-plus-rank-one form.
template <int D>
struct PrincipalTangent {
  Vec<D> diag;
  double c;
  Mat<D> matrix() const {
    Mat<D> m = Mat<D>::Constant(c);
    m.diagonal() += diag;
    return m;
  }
};

// An inverted or collapsed F (a singular value <= 0) has no Hencky strain; its singular value is
// taken as this (log(1e-12) = -27.6 is an enormous but finite compression that pushes it back open).
inline constexpr double kSigmaFloor = 1e-12;

// The stretches whose logs are the Hencky strains: f̂ itself when positive, however small (the log
// of the smallest double is -745, finite; flooring a positive f̂ would change the volume the
// return mapping keeps), kSigmaFloor when f̂ <= 0. A NaN stays NaN for the caller's checks.
template <int D>
inline Vec<D> henckyStretch(const Vec<D>& sigma) {
  return sigma.unaryExpr([](double s) { return s <= 0 ? kSigmaFloor : s; });
}

template <int D>
inline Vec<D> henckyStrain(const Vec<D>& sigma) {
  return henckyStretch<D>(sigma).array().log().matrix();
}

template <int D>
inline double henckyEnergy(const Elasticity& e, const Vec<D>& h) {
  const double tr = h.sum();
  switch (e.model) {
    case Model::StvkHencky:
      return e.mu * h.squaredNorm() + 0.5 * e.lambda * tr * tr;
    case Model::Quartic:
      return kQuarticA * (e.mu * h.array().square().square().sum() + 0.5 * e.lambda * (tr * tr) * (tr * tr));
    case Model::UnilateralQuartic: {
      const double m = std::min(tr, 0.0);
      return kQuarticA * (e.mu * h.cwiseMin(0.0).array().square().square().sum() + 0.5 * e.lambda * (m * m) * (m * m));
    }
    default:
      return 0;
  }
}

template <int D>
inline Vec<D> henckyKirchhoff(const Elasticity& e, const Vec<D>& h) {
  const double tr = h.sum();
  switch (e.model) {
    case Model::StvkHencky:
      return 2 * e.mu * h + Vec<D>::Constant(e.lambda * tr);
    case Model::Quartic:
      return 4 * kQuarticA * e.mu * h.array().cube().matrix() +
             Vec<D>::Constant(2 * kQuarticA * e.lambda * tr * tr * tr);
    case Model::UnilateralQuartic: {
      const double m = std::min(tr, 0.0);
      return 4 * kQuarticA * e.mu * h.cwiseMin(0.0).array().cube().matrix() +
             Vec<D>::Constant(2 * kQuarticA * e.lambda * m * m * m);
    }
    default:
      return Vec<D>::Zero();
  }
}

template <int D>
inline PrincipalTangent<D> henckyTangent(const Elasticity& e, const Vec<D>& h) {
  const double tr = h.sum();
  switch (e.model) {
    case Model::StvkHencky:
      return {Vec<D>::Constant(2 * e.mu), e.lambda};
    case Model::Quartic:
      return {12 * kQuarticA * e.mu * h.array().square().matrix(), 6 * kQuarticA * e.lambda * tr * tr};
    case Model::UnilateralQuartic: {
      const double m = std::min(tr, 0.0);
      return {12 * kQuarticA * e.mu * h.cwiseMin(0.0).array().square().matrix(),
              6 * kQuarticA * e.lambda * m * m};
    }
    default:
      return {Vec<D>::Zero(), 0.0};
  }
}

}  // namespace caldera
