// Drucker–Prager yield surface in principal Kirchhoff stress (spec §2.2):
//   y(τ̂) = ||τ̂ - mean(τ̂)||_2 + α Σ τ̂_i <= 0.
#pragma once
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/types.hpp"

namespace caldera {

struct DruckerPrager {
  double alpha = 0;

  // α = sqrt(2/3) · 2 sin φ / (3 - sin φ). Used unchanged in 2D (as Klár et al.), where it is a plane
  // friction angle asin(sqrt(2) α), slightly below φ.
  static DruckerPrager fromFrictionAngle(double degrees) {
    if (!(std::isfinite(degrees) && degrees >= 0 && degrees < 90))
      throw InputError("friction angle must be in [0, 90) degrees, got " + std::to_string(degrees));
    const double s = std::sin(degrees * M_PI / 180.0);
    return {std::sqrt(2.0 / 3.0) * 2 * s / (3 - s)};
  }
  static DruckerPrager fromAlpha(double alpha) {
    if (!(std::isfinite(alpha) && alpha >= 0))
      throw InputError("alpha must be a finite number >= 0, got " + std::to_string(alpha));
    return {alpha};
  }

  template <int D>
  double yield(const Vec<D>& tau) const {
    const double tr = tau.sum();
    return (tau.array() - tr / D).matrix().norm() + alpha * tr;
  }
};

}  // namespace caldera
