#include "material/model.hpp"

#include <cmath>

#include "core/error.hpp"

namespace caldera {

namespace {
struct Named {
  const char* name;
  Model model;
};
constexpr Named kModels[] = {{"stvk_hencky", Model::StvkHencky},
                             {"quartic", Model::Quartic},
                             {"unilateral_quartic", Model::UnilateralQuartic},
                             {"fixed_corotated", Model::FixedCorotated},
                             {"neo_hookean", Model::NeoHookean}};

std::string allowed(bool henckyOnly) {
  std::string s;
  for (const auto& m : kModels) {
    if (henckyOnly && !isHencky(m.model)) continue;
    if (!s.empty()) s += ", ";
    s += m.name;
  }
  return s;
}
}  // namespace

Model parseModel(const std::string& name) {
  for (const auto& m : kModels)
    if (name == m.name) return m.model;
  throw InputError("unknown model '" + name + "' (allowed: " + allowed(false) + ")");
}

Model parseHenckyModel(const std::string& name) {
  for (const auto& m : kModels)
    if (name == m.name && isHencky(m.model)) return m.model;
  throw InputError("unknown plastic model '" + name + "' (allowed: " + allowed(true) + ")");
}

const char* modelName(Model model) {
  for (const auto& m : kModels)
    if (m.model == model) return m.name;
  return "?";
}

void validate(const Elasticity& e, const std::string& what) {
  if (!(std::isfinite(e.mu) && e.mu > 0))
    throw InputError(what + ": mu must be a finite number > 0, got " + std::to_string(e.mu));
  if (!(std::isfinite(e.lambda) && e.lambda >= 0))
    throw InputError(what + ": lambda must be a finite number >= 0, got " + std::to_string(e.lambda));
}

}  // namespace caldera
