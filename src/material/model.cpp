#include "material/model.hpp"

#include <cmath>

#include "core/error.hpp"

namespace caldera {

Model parseHenckyModel(const std::string& name) {
  const auto& names = modelNames();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (name == names[i] && isHencky(static_cast<Model>(i))) return static_cast<Model>(i);
  throw InputError("unknown plastic model '" + name + "' (allowed: " + henckyModelNames(", ") + ")");
}

std::string henckyModelNames(const std::string& separator) {
  std::string s;
  for (std::size_t i = 0; i < modelNames().size(); ++i)
    if (isHencky(static_cast<Model>(i))) s += (s.empty() ? "" : separator) + modelNames()[i];
  return s;
}

void validate(const Elasticity& e, const std::string& what) {
  if (!(std::isfinite(e.mu) && e.mu > 0))
    throw InputError(what + ": mu must be a finite number > 0, got " + std::to_string(e.mu));
  if (!(std::isfinite(e.lambda) && e.lambda >= 0))
    throw InputError(what + ": lambda must be a finite number >= 0, got " + std::to_string(e.lambda));
}

}  // namespace caldera
