// One entry of a scene's `materials`, read and validated against the scene read so far.
#pragma once
#include "scene/scene.hpp"
#include "scene/yaml_check.hpp"

namespace caldera {

// The entry `f` of `materials`, checked against the scene's effects and dimension (already read):
// the parameter sets those effects need, the friction law, the tables. Throws InputError.
MaterialSpec readMaterial(const yamlcheck::Field& f, const Scene& scene);
// A key that belongs to an effect the scene does not enable is a mistake, not a no-op.
void requireEffect(const yamlcheck::Field& f, const Scene& scene, Effect e);

}  // namespace caldera
