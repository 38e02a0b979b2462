#include "particles/seeding.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"
#include "core/stop_flag.hpp"
#include "scene/particle_file.hpp"

#include <algorithm>
#include <cmath>

namespace caldera {
namespace {

// splitmix64: a counter-based generator, so a point's jitter depends only on its global index.
double uniform01(std::uint64_t counter, unsigned seed) {
  std::uint64_t z = counter * 0x9E3779B97F4A7C15ull + seed * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (z >> 11) * (1.0 / 9007199254740992.0);
}

template <int D>
struct Point {
  Vec<D> x, v;
  double temperature, mass, volume;
};

template <int D>
bool insideShape(const BodySpec& body, const Vec<D>& x) {
  if (body.shape == Shape::Sphere) {
    double r2 = 0;
    for (int a = 0; a < D; ++a) r2 += (x[a] - body.center[a]) * (x[a] - body.center[a]);
    return r2 <= body.radius * body.radius;
  }
  for (int a = 0; a < D; ++a)
    if (x[a] < body.lower[a] || x[a] > body.upper[a]) return false;
  return true;
}

template <int D> Vec<D> toVec(const std::vector<double>& v) { return Eigen::Map<const Vec<D>>(v.data()); }

// Calls emit(point) for every particle of `body`, in the same order on every rank.
template <int D, class Emit>
void visitBody(const Scene& scene, const BodySpec& body, Emit&& emit) {
  const MaterialSpec& mat = scene.materials[body.material_index];
  if (body.shape == Shape::File) {
    // Validated when the scene was loaded; the defaults fill what the file leaves out.
    const double cellShare = std::pow(scene.dx, D) / body.particles_per_cell;
    for (const ParticleRow& row : readParticleFile(body.path, D, scene.lower, scene.upper).rows) {
      Point<D> pt;
      pt.x = toVec<D>(row.x);
      pt.v = toVec<D>(row.v.empty() ? body.velocity : row.v);
      pt.temperature = row.temperature.value_or(body.temperature);
      pt.volume = row.volume.value_or(cellShare);
      pt.mass = row.mass.value_or(mat.density * pt.volume);
      emit(pt);
    }
    return;
  }
  const int perAxis = std::max(1, static_cast<int>(std::lround(std::pow(body.particles_per_cell, 1.0 / D))));
  int perCell = 1;
  for (int a = 0; a < D; ++a) perCell *= perAxis;
  const double volume = std::pow(scene.dx, D) / perCell;
  Vec<D> lo, hi;
  for (int a = 0; a < D; ++a) {
    lo[a] = body.shape == Shape::Sphere ? body.center[a] - body.radius : body.lower[a];
    hi[a] = body.shape == Shape::Sphere ? body.center[a] + body.radius : body.upper[a];
  }
  const double h = scene.dx / perAxis;
  IVec<D> n;
  for (int a = 0; a < D; ++a) n[a] = std::max(1, static_cast<int>(std::lround((hi[a] - lo[a]) / h)));
  const std::uint64_t total = D == 2 ? std::uint64_t(n[0]) * n[1] : std::uint64_t(n[0]) * n[1] * n[2];
  Point<D> pt;
  pt.v = toVec<D>(body.velocity);
  pt.temperature = body.temperature;
  pt.volume = volume;
  pt.mass = mat.density * volume;
  for (std::uint64_t k = 0; k < total; ++k) {
    if ((k & 0xffff) == 0 && stopFlag()) return;  // SIGTERM/SIGINT during set-up (seedBodies agrees)
    std::uint64_t r = k;
    for (int a = 0; a < D; ++a) {
      const double jitter = body.jitter ? uniform01(k * D + a, scene.seed + body.line) - 0.5 : 0.0;
      pt.x[a] = lo[a] + (static_cast<double>(r % n[a]) + 0.5 + jitter) * h;
      r /= n[a];
    }
    if (insideShape<D>(body, pt.x)) emit(pt);
  }
}

template <int D>
std::vector<std::uint64_t> countBodies(const Scene& scene) {
  std::vector<std::uint64_t> counts;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const BodySpec& body = scene.bodies[i];
    std::uint64_t n = 0;
    visitBody<D>(scene, body, [&](const Point<D>& pt) {
      // Every rank sees every point: a bad one (a mass that overflows density x volume) stops all.
      if (!(pt.x.allFinite() && pt.v.allFinite() && std::isfinite(pt.temperature) && std::isfinite(pt.mass) &&
            pt.mass > 0 && pt.volume > 0))
        throw InputError(scene.file + ":" + std::to_string(body.line) + ": bodies[" + std::to_string(i) +
                         "]: particle " + std::to_string(n) +
                         " has a non-finite position, velocity or temperature, or a mass or volume that is not > 0");
      ++n;
    });
    if (n == 0 && !stopFlag())
      throw InputError(scene.file + ":" + std::to_string(body.line) + ": bodies[" + std::to_string(i) +
                       "]: holds no particles (the body is smaller than the particle spacing dx / n = " +
                       std::to_string(scene.dx / std::lround(std::pow(body.particles_per_cell, 1.0 / D))) +
                       " m); make it larger, or raise particles_per_cell");
    counts.push_back(n);
  }
  return counts;
}

}  // namespace

void visitSeeds(const Scene& scene, std::size_t b, const std::function<void(const double*, double)>& visit) {
  if (scene.dimension == 2)
    visitBody<2>(scene, scene.bodies[b], [&](const Point<2>& pt) { visit(pt.x.data(), pt.temperature); });
  else
    visitBody<3>(scene, scene.bodies[b], [&](const Point<3>& pt) { visit(pt.x.data(), pt.temperature); });
}

double estimateParticles(const Scene& scene) {
  const int D = scene.dimension;
  double total = 0;
  for (const BodySpec& body : scene.bodies) {
    if (body.shape == Shape::File) {
      total += static_cast<double>(readParticleFile(body.path, D, scene.lower, scene.upper).rows.size());
      continue;
    }
    // The seeding lattice's points in the body's bounding box (visitBody), times the share of the
    // box a sphere fills.
    const double perAxis = std::max(1.0, std::round(std::pow(body.particles_per_cell, 1.0 / D)));
    const double h = scene.dx / perAxis;
    double n = 1;
    for (int a = 0; a < D; ++a) {
      const double extent = body.shape == Shape::Sphere ? 2 * body.radius : body.upper[a] - body.lower[a];
      n *= std::max(1.0, std::round(extent / h));
    }
    if (body.shape == Shape::Sphere) n *= D == 2 ? M_PI / 4 : M_PI / 6;
    total += n;
  }
  return total;
}

std::vector<std::uint64_t> countParticles(const Scene& scene) {
  return scene.dimension == 2 ? countBodies<2>(scene) : countBodies<3>(scene);
}

template <int D>
void seedBodies(MPI_Comm comm, const Scene& scene, Particles<D>& P, std::optional<FieldId> temperature) {
  int rank, size;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  // This rank keeps its share [first, last) of the global index.
  std::uint64_t total = 0;
  for (std::uint64_t n : countBodies<D>(scene)) total += n;
  const std::uint64_t first = total * rank / size, last = total * (rank + 1) / size;
  std::vector<Point<D>> kept;
  std::vector<int> keptMaterial;
  std::vector<std::uint64_t> ids;
  std::uint64_t index = 0;
  for (const BodySpec& body : scene.bodies)
    visitBody<D>(scene, body, [&](const Point<D>& pt) {
      if (index >= first && index < last) {
        kept.push_back(pt);
        keptMaterial.push_back(body.material_index);
        ids.push_back(index);
      }
      ++index;
    });
  // A stop signal cut the loops short on some rank: every rank stops here, nothing was written.
  int stop = stopFlag() ? 1 : 0, anyStop = 0;
  CALDERA_MPI(MPI_Allreduce(&stop, &anyStop, 1, MPI_INT, MPI_MAX, comm));
  if (anyStop) throw StoppedDuringSetup("stopped by a signal while seeding the particles; nothing was written");
  const std::size_t old = P.size();
  P.resize(old + kept.size());
  for (std::size_t q = 0; q < kept.size(); ++q) {
    const std::size_t p = old + q;
    P.integers(P.id)[p] = static_cast<std::int64_t>(ids[q]);
    P.integers(P.material)[p] = keptMaterial[q];
    P.data(P.mass)[p] = kept[q].mass;
    P.data(P.volume0)[p] = kept[q].volume;
    P.template as<Vec<D>>(P.x)[p] = kept[q].x;
    P.template as<Vec<D>>(P.v)[p] = kept[q].v;
    if (temperature) P.data(*temperature)[p] = kept[q].temperature;
  }
}

template void seedBodies<2>(MPI_Comm, const Scene&, Particles<2>&, std::optional<FieldId>);
template void seedBodies<3>(MPI_Comm, const Scene&, Particles<3>&, std::optional<FieldId>);

}  // namespace caldera
