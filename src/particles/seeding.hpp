// Initial particles of a scene's bodies. Points are placed on a lattice of `per axis` points per
// grid cell (optionally jittered with a counter-based random number, so the result does not depend
// on the rank count); rank r keeps the points whose global index falls in its share, and the
// Simulation then migrates them to their owners. Particles files are read by every rank the same way.
#pragma once
#include "scene/scene.hpp"
#include "particles/particles.hpp"

#include <mpi.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace caldera {

// The number of particles each body of the scene seeds (no MPI, nothing allocated per particle).
// Throws InputError naming the body for a body that holds no particles or a particle whose state
// is not finite (mass and volume > 0).
std::vector<std::uint64_t> countParticles(const Scene& scene);
// The particle count from the bodies' sizes alone, in constant time per box or sphere (files: their
// rows): what the memory estimate needs before a loop over 1e11 points would hang.
double estimateParticles(const Scene& scene);

// Calls visit(x, temperature) for every particle that body `b` seeds, in seeding order (x: the
// scene's dimension of coordinates): checks of the initial state without seeding (start_warnings).
void visitSeeds(const Scene& scene, std::size_t b, const std::function<void(const double* x, double temperature)>& visit);

// Adds this rank's share of every body's particles: id, material, mass, volume0, position,
// velocity, and the initial temperature when heat gives its `temperature` field. A stop signal
// (core/stop_flag.hpp) during the loops throws StoppedDuringSetup on every rank. Collective.
template <int D>
void seedBodies(MPI_Comm comm, const Scene& scene, Particles<D>& particles, std::optional<FieldId> temperature);

}  // namespace caldera
