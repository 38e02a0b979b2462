#include "material/model.hpp"

#include <cmath>

#include "core/error.hpp"

namespace caldera {

void validate(const Elasticity& e, const std::string& what) {
  if (!(std::isfinite(e.mu) && e.mu > 0))
    throw InputError(what + ": mu must be a finite number > 0, got " + std::to_string(e.mu));
  if (!(std::isfinite(e.lambda) && e.lambda >= 0))
    throw InputError(what + ": lambda must be a finite number >= 0, got " + std::to_string(e.lambda));
}

}  // namespace caldera
