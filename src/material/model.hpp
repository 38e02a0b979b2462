// The elastic models Caldera knows and their Lame parameters.
#pragma once
#include <string>

#include "scene/scene.hpp"  // Model, its names and parseHenckyModel

namespace caldera {

struct Elasticity {
  Model model = Model::StvkHencky;
  double mu = 0, lambda = 0;
};

// a = argmin_a ∫_{1/4}^{1} (a (x - 1)^4 - log^2 x)^2 dx, the notes' value (spec §2.1).
inline constexpr double kQuarticA = 6.254421582537118;

// Throws InputError unless mu > 0 and lambda >= 0 are finite (what: where the values came from).
void validate(const Elasticity& e, const std::string& what = "elasticity");

}  // namespace caldera
