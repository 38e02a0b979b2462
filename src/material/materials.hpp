// The scene's materials resolved into the objects the kernels use.
#pragma once
#include "scene/scene.hpp"
#include "material/drucker_prager.hpp"
#include "material/model.hpp"

#include <optional>
#include <vector>

namespace caldera {

struct Material {
  const MaterialSpec* spec;
  Elasticity elasticity;
  std::optional<DruckerPrager> yield;  // set for sand models when the scene enables plasticity
};

std::vector<Material> resolveMaterials(const Scene& scene);

}  // namespace caldera
