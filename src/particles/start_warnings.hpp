// Pitfalls of a scene's initial state that are not errors: `caldera check` and `caldera run` print
// them on rank 0 to stderr ("caldera: warning: ..."). docs/scene.md, "Warnings".
//  - Initial thermal strain: with thermal_expansion, a body whose particles start more than
//    kThermalStrainWarning from the stress-free stretch, |beta (theta - theta_ref)|; the first step
//    meets all of it at once (a 900 K body at reference_temperature 300 K with beta = 1e-3 starts
//    60 % stretched and explodes).
//  - A wall with a prescribed temperature whose layer (the boundaries.cells node rows it holds,
//    between the face and the wall plane) holds particles at the start: those are held at the
//    wall's temperature whatever they carry (docs/heat.md).
// Visits every particle the bodies seed (as countParticles does), allocating nothing per particle.
#pragma once
#include "scene/scene.hpp"

#include <string>
#include <vector>

namespace caldera {

inline constexpr double kThermalStrainWarning = 0.03;

std::vector<std::string> startWarnings(const Scene& scene);

}  // namespace caldera
