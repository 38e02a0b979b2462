// The elastic models Caldera knows and their Lame parameters.
#pragma once
#include <string>

namespace caldera {

// The three Hencky models are the sand models (spec §2.1); the other two serve the mechanics
// verification and elastic scenes.
enum class Model { StvkHencky, Quartic, UnilateralQuartic, FixedCorotated, NeoHookean };

struct Elasticity {
  Model model = Model::StvkHencky;
  double mu = 0, lambda = 0;
};

// a = argmin_a ∫_{1/4}^{1} (a (x - 1)^4 - log^2 x)^2 dx, the notes' value (spec §2.1).
inline constexpr double kQuarticA = 6.254421582537118;

inline bool isHencky(Model m) {
  return m == Model::StvkHencky || m == Model::Quartic || m == Model::UnilateralQuartic;
}

// Names as written in scenes and on the command line: stvk_hencky, quartic, unilateral_quartic,
// fixed_corotated, neo_hookean. parseModel throws InputError naming the allowed values.
Model parseModel(const std::string& name);
// Only the Hencky models (the ones with a return mapping).
Model parseHenckyModel(const std::string& name);
const char* modelName(Model m);

// Throws InputError unless mu > 0 and lambda >= 0 are finite (what: where the values came from).
void validate(const Elasticity& e, const std::string& what = "elasticity");

}  // namespace caldera
