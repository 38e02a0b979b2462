#include "particles/seeding.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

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

struct Point {
  std::vector<double> x, v;
  double temperature, mass, volume;
};

// The rows of a particles file: a CSV with a header naming its columns.
std::vector<Point> readParticlesFile(const Scene& scene, const BodySpec& body, int D) {
  std::string path = body.path;
  if (!path.empty() && path[0] != '/') {
    const auto slash = scene.file.find_last_of('/');
    if (slash != std::string::npos) path = scene.file.substr(0, slash + 1) + path;
  }
  std::ifstream in(path);
  const std::string where = scene.file + ":" + std::to_string(body.line) + ": bodies: ";
  if (!in) throw InputError(where + "cannot read particles file '" + path + "'");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) {
      name.erase(0, name.find_first_not_of(" \t\r"));
      name.erase(name.find_last_not_of(" \t\r") + 1);
      header.push_back(name);
    }
  }
  auto column = [&](const std::string& name) {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return static_cast<int>(c);
    return -1;
  };
  const char* axes[] = {"x", "y", "z"};
  const char* vel[] = {"vx", "vy", "vz"};
  std::vector<int> xc(D), vc(D);
  for (int a = 0; a < D; ++a) {
    xc[a] = column(axes[a]);
    vc[a] = column(vel[a]);
    if (xc[a] < 0)
      throw InputError(path + ":1: missing column '" + axes[a] +
                       "'; columns: x, y[, z] required; vx, vy[, vz], temperature, mass, volume optional");
  }
  const int tc = column("temperature"), mc = column("mass"), Vc = column("volume");
  std::vector<Point> points;
  int lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double value = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) throw InputError(path + ":" + std::to_string(lineNo) + ": not a number: '" + cell + "'");
      row.push_back(value);
    }
    if (row.size() != header.size())
      throw InputError(path + ":" + std::to_string(lineNo) + ": expected " + std::to_string(header.size()) +
                       " values, found " + std::to_string(row.size()));
    Point p;
    for (int a = 0; a < D; ++a) {
      p.x.push_back(row[xc[a]]);
      p.v.push_back(vc[a] >= 0 ? row[vc[a]] : (body.velocity.empty() ? 0.0 : body.velocity[a]));
      if (row[xc[a]] < scene.lower[a] || row[xc[a]] > scene.upper[a])
        throw InputError(path + ":" + std::to_string(lineNo) + ": particle outside the domain");
    }
    p.temperature = tc >= 0 ? row[tc] : body.temperature;
    p.mass = mc >= 0 ? row[mc] : -1;
    p.volume = Vc >= 0 ? row[Vc] : -1;
    points.push_back(p);
  }
  return points;
}

template <int D>
bool insideShape(const BodySpec& body, const Vec<D>& x) {
  if (body.shape == "sphere") {
    double r2 = 0;
    for (int a = 0; a < D; ++a) r2 += (x[a] - body.center[a]) * (x[a] - body.center[a]);
    return r2 <= body.radius * body.radius;
  }
  for (int a = 0; a < D; ++a)
    if (x[a] < body.lower[a] || x[a] > body.upper[a]) return false;
  return true;
}

}  // namespace

template <int D>
void seedBodies(MPI_Comm comm, const Scene& scene, Particles<D>& P, FieldId temperature) {
  int rank, size;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  // Pass 1 counts, pass 2 keeps this rank's share [first, last) of the global index.
  std::vector<Point> kept;
  std::vector<int> keptMaterial;
  std::uint64_t index = 0;
  auto visit = [&](auto&& emit) {
    index = 0;
    for (const auto& body : scene.bodies) {
      const auto& mat = scene.materials[body.material_index];
      if (body.shape == "file") {
        for (auto& pt : readParticlesFile(scene, body, D)) {
          if (pt.volume < 0) pt.volume = std::pow(scene.dx, D) / std::max(1, body.particles_per_cell);
          if (pt.mass < 0) pt.mass = mat.density * pt.volume;
          emit(pt, body);
        }
        continue;
      }
      const int perAxis = std::max(1, static_cast<int>(std::lround(std::pow(body.particles_per_cell, 1.0 / D))));
      int perCell = 1;
      for (int a = 0; a < D; ++a) perCell *= perAxis;
      const double volume = std::pow(scene.dx, D) / perCell;
      Vec<D> lo, hi;
      for (int a = 0; a < D; ++a) {
        lo[a] = body.shape == "sphere" ? body.center[a] - body.radius : body.lower[a];
        hi[a] = body.shape == "sphere" ? body.center[a] + body.radius : body.upper[a];
      }
      const double h = scene.dx / perAxis;
      IVec<D> n;
      for (int a = 0; a < D; ++a) n[a] = std::max(1, static_cast<int>(std::lround((hi[a] - lo[a]) / h)));
      const std::uint64_t total = D == 2 ? std::uint64_t(n[0]) * n[1] : std::uint64_t(n[0]) * n[1] * n[2];
      for (std::uint64_t k = 0; k < total; ++k) {
        Vec<D> x;
        std::uint64_t r = k;
        for (int a = 0; a < D; ++a) {
          const double jitter = body.jitter ? uniform01(k * D + a, scene.seed + body.line) - 0.5 : 0.0;
          x[a] = lo[a] + (static_cast<double>(r % n[a]) + 0.5 + jitter) * h;
          r /= n[a];
        }
        if (!insideShape<D>(body, x)) continue;
        Point pt;
        pt.x.assign(x.data(), x.data() + D);
        pt.v = body.velocity.empty() ? std::vector<double>(D, 0.0) : body.velocity;
        pt.temperature = body.temperature;
        pt.volume = volume;
        pt.mass = mat.density * volume;
        emit(pt, body);
      }
    }
  };
  visit([&](const Point&, const BodySpec&) { ++index; });
  const std::uint64_t total = index;
  const std::uint64_t first = total * rank / size, last = total * (rank + 1) / size;
  std::vector<std::uint64_t> ids;
  visit([&](const Point& pt, const BodySpec& body) {
    if (index >= first && index < last) {
      kept.push_back(pt);
      keptMaterial.push_back(body.material_index);
      ids.push_back(index);
    }
    ++index;
  });
  const std::size_t old = P.size();
  P.resize(old + kept.size());
  for (std::size_t q = 0; q < kept.size(); ++q) {
    const std::size_t p = old + q;
    P.data(P.id)[p] = static_cast<double>(ids[q]);
    P.data(P.material)[p] = keptMaterial[q];
    P.data(P.mass)[p] = kept[q].mass;
    P.data(P.volume0)[p] = kept[q].volume;
    for (int a = 0; a < D; ++a) {
      P.template as<Vec<D>>(P.x)[p][a] = kept[q].x[a];
      P.template as<Vec<D>>(P.v)[p][a] = kept[q].v[a];
    }
    if (temperature >= 0) P.data(temperature)[p] = kept[q].temperature;
  }
}

template void seedBodies<2>(MPI_Comm, const Scene&, Particles<2>&, FieldId);
template void seedBodies<3>(MPI_Comm, const Scene&, Particles<3>&, FieldId);

}  // namespace caldera
