#include "material/drucker_prager.hpp"

namespace caldera {

void MuOfI::validate() const {
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(mu_s) && mu_s >= 0)) throw InputError("mu_s must be a finite number >= 0, got " + std::to_string(mu_s));
  if (!(finite(mu_2) && mu_2 >= mu_s))
    throw InputError("mu_2 must be finite and >= mu_s (" + std::to_string(mu_s) + "), got " + std::to_string(mu_2));
  if (!(finite(I_0) && I_0 > 0)) throw InputError("I_0 must be a finite number > 0, got " + std::to_string(I_0));
  if (!(finite(grain_diameter) && grain_diameter > 0))
    throw InputError("grain_diameter must be a finite number > 0, got " + std::to_string(grain_diameter));
  if (!(finite(grain_density) && grain_density > 0))
    throw InputError("grain_density must be a finite number > 0, got " + std::to_string(grain_density));
}

void throwBadFrictionAngle(double degrees) {
  throw InputError("friction angle must be in [0, 90) degrees, got " + std::to_string(degrees));
}

void throwBadAlpha(double alpha) { throw InputError("alpha must be a finite number >= 0, got " + std::to_string(alpha)); }

}  // namespace caldera
