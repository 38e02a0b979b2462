// The particle fields an effect adds, one bundle per effect: engaged (std::optional) when the scene
// enables the effect, registered once by the Simulation and passed to whoever reads them. With
// Scene::has at set-up, an engaged bundle is how the code says "this effect is on".
#pragma once
#include "particles/particles.hpp"

#include <optional>

namespace caldera {

// Sand: the materials that yield (the Drucker–Prager return mapping).
struct SandFields {
  FieldId plastic_strain, return_case;
  std::optional<FieldId> dilation;  // ln J_P stored at the tip: a material with the volume correction
};

// Phase change: the latent-heat buffer L m f and the liquid fraction f.
struct PhaseFields {
  FieldId latent_heat, liquid_fraction;
};

}  // namespace caldera
