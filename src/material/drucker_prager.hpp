// Drucker–Prager yield surface in principal Kirchhoff stress (spec §2.2):
//   y(τ̂) = ||τ̂ - mean(τ̂)||_2 + α Σ τ̂_i <= 0,
// with α from a friction angle φ and a match to Mohr–Coulomb (docs/sand.md, "friction match"), or
// from a rate-dependent friction coefficient μ(I).
#pragma once
#include <cmath>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "core/types.hpp"
#include "scene/scene.hpp"  // FrictionMatch and its names, MuOfIParameters

namespace caldera {

// Rate-dependent friction (GDR MiDi 2004; Jop, Forterre & Pouliquen 2006):
//   μ(I) = μ_s + (μ_2 − μ_s)/(1 + I_0/I),  I = γ̇_p d √(ρ_s/p),
// with γ̇ = √(2 D:D) (simple shear at rate γ̇ has γ̇) and p = −tr σ/D. α = √2 μ/D makes τ_xy/p = μ in
// simple shear in 2D and 3D, so μ(I) goes through no friction match.
struct MuOfI : MuOfIParameters {

  double mu(double I) const { return mu_s + (mu_2 - mu_s) / (1 + I_0 / I); }  // μ_s at I = 0, μ_2 at I = ∞
  double dmu(double I) const {  // dμ/dI; 0 at I = ∞
    const double s = I + I_0;
    return (mu_2 - mu_s) * I_0 / (s * s);
  }
  // Throws InputError unless 0 <= μ_s <= μ_2, I_0 > 0, d > 0 and ρ_s > 0 (all finite).
  void validate() const;  // drucker_prager.cpp: the messages stay out of the kernels (core/isa.hpp)
};

// α of a friction coefficient μ in dimension D: τ_xy/p = μ in simple shear.
inline double alphaOfMu(double mu, int dim) { return std::sqrt(2.0) * mu / dim; }

// InputError naming the value (drucker_prager.cpp).
[[noreturn]] void throwBadFrictionAngle(double degrees);
[[noreturn]] void throwBadAlpha(double alpha);

struct DruckerPrager {
  double alpha = 0;
  // Rate-dependent friction: α = alphaOfMu(μ(I)) in the projection; `alpha` is then the static cone
  // (μ_s, I = 0), which decides whether a trial state is elastic.
  std::optional<MuOfI> mu_of_I;

  // With s = sin φ (||dev τ̂|| = sqrt(2 J2)), the cone through Mohr–Coulomb's
  //   plane_strain (2D): every in-plane state, α = s/√2 (the 2D cone is Mohr–Coulomb itself);
  //   compression: compression corners (triaxial compression), α = √(2/3)·2s/(3 - s) (Klár et al.);
  //   extension:   extension corners, α = √(2/3)·2s/(3 + s);
  //   inscribed:   tangent to its faces, α = √(2/3)·s/√(3 + s²).
  // The dimension decides which make sense (frictionMatchNames(d)); that is the caller's check.
  static DruckerPrager fromFrictionAngle(double degrees, FrictionMatch match) {
    if (!(std::isfinite(degrees) && degrees >= 0 && degrees < 90)) throwBadFrictionAngle(degrees);
    const double s = std::sin(degrees * M_PI / 180.0);
    switch (match) {
      case FrictionMatch::PlaneStrain: return {s / std::sqrt(2.0), std::nullopt};
      case FrictionMatch::Compression: return {std::sqrt(2.0 / 3.0) * 2 * s / (3 - s), std::nullopt};
      case FrictionMatch::Extension: return {std::sqrt(2.0 / 3.0) * 2 * s / (3 + s), std::nullopt};
      default: return {std::sqrt(2.0 / 3.0) * s / std::sqrt(3 + s * s), std::nullopt};
    }
  }
  static DruckerPrager fromMuOfI(const MuOfI& law, int dim) {
    law.validate();
    return {alphaOfMu(law.mu_s, dim), law};
  }
  static DruckerPrager fromAlpha(double alpha) {
    if (!(std::isfinite(alpha) && alpha >= 0)) throwBadAlpha(alpha);
    return {alpha, std::nullopt};
  }

  template <int D>
  double yield(const Vec<D>& tau) const {
    const double tr = tau.sum();
    return (tau.array() - tr / D).matrix().norm() + alpha * tr;
  }
};

// The match named `name` for dimension `dim`, or InputError naming the allowed values there.
inline FrictionMatch parseFrictionMatch(const std::string& name, int dim) {
  const auto allowed = frictionMatchNames(dim);
  for (const auto& a : allowed)
    if (a == name)
      for (std::size_t i = 0; i < frictionMatchNames().size(); ++i)
        if (frictionMatchNames()[i] == name) return static_cast<FrictionMatch>(i);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw InputError("friction match '" + name + "' does not apply in " + std::to_string(dim) + "D (allowed: " + list +
                   ")");
}

}  // namespace caldera
