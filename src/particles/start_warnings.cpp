#include "particles/start_warnings.hpp"

#include "particles/seeding.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>

namespace caldera {

namespace {

const char* const kWallNames[] = {"x_lower", "x_upper", "y_lower", "y_upper", "z_lower", "z_upper"};

std::string bodyName(const Scene& s, std::size_t b) {
  return s.file + ":" + std::to_string(s.bodies[b].line) + ": bodies[" + std::to_string(b) + "]";
}

}  // namespace

std::vector<std::string> startWarnings(const Scene& s) {
  std::vector<std::string> out;
  const int D = s.dimension, walls = 2 * D;
  const bool expansion = s.has(Effect::ThermalExpansion);
  // A lower wall's layer holds the node rows up to lower + (cells - 1) dx, an upper wall's from
  // upper - (cells - 1) dx (heat/heat_geometry.hpp); the particles strictly between face and plane.
  const double depth = (s.boundary_cells - 1) * s.dx;
  std::vector<std::uint64_t> held(walls, 0);
  std::vector<std::size_t> firstBody(walls, s.bodies.size());
  std::uint64_t total = 0;
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    const MaterialSpec& m = s.materials[s.bodies[b].material_index];
    const double beta = m.expansion_coefficient.value_or(0), reference = m.reference_temperature.value_or(0);
    const bool strain = expansion && beta != 0 && m.reference_temperature.has_value();
    double worst = 0, worstTemperature = 0;
    visitSeeds(s, b, [&](const double* x, double theta) {
      ++total;
      if (strain && std::abs(beta * (theta - reference)) > worst) {
        worst = std::abs(beta * (theta - reference));
        worstTemperature = theta;
      }
      for (int w = 0; w < walls; ++w) {
        if (!s.walls[w].temperature || !s.has(Effect::Heat)) continue;
        const int a = w / 2;
        const bool inside = w % 2 == 0 ? x[a] < s.lower[a] + depth : x[a] > s.upper[a] - depth;
        if (inside && held[w]++ == 0) firstBody[w] = b;
      }
    });
    if (worst > kThermalStrainWarning) {
      std::ostringstream os;
      os << bodyName(s, b) << ": starts at " << worstTemperature << " K, " << worstTemperature - reference
         << " K from material '" << m.name << "''s reference_temperature " << reference << " K: with expansion_coefficient "
         << beta << " /K that is a thermal strain of " << std::setprecision(3) << 100 * worst
         << " % (thermal_expansion), which the first step meets all at once (warned above "
         << 100 * kThermalStrainWarning << " %). Set reference_temperature to the temperature at which the body is "
         << "stress-free, or start it nearer to it";
      out.push_back(os.str());
    }
  }
  for (int w = 0; w < walls; ++w) {
    if (held[w] == 0) continue;
    const int a = w / 2;
    const char axis = "xyz"[a];
    const double plane = w % 2 == 0 ? s.lower[a] + depth : s.upper[a] - depth;
    std::ostringstream os;
    os << s.file << ": boundaries." << kWallNames[w] << ": its temperature " << *s.walls[w].temperature
       << " K holds the layer of boundaries.cells = " << s.boundary_cells << " node rows, " << axis
       << (w % 2 == 0 ? " < " : " > ") << plane << " m, and " << held[w] << " of " << total
       << " particles start inside it (the first in " << bodyName(s, firstBody[w])
       << "): they will be held at " << *s.walls[w].temperature << " K. Start the bodies at " << axis
       << (w % 2 == 0 ? " >= " : " <= ") << plane << " m, or lower boundaries.cells (docs/heat.md)";
    out.push_back(os.str());
  }
  return out;
}

}  // namespace caldera
