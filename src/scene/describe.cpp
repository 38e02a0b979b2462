// describe(): the resolved scene as `caldera check` prints it, every default filled in. The units
// are the schema's (scene/schema.hpp).
#include <cmath>
#include <sstream>

#include "scene/scene.hpp"
#include "scene/number_text.hpp"
#include "scene/schema.hpp"
#include "scene/yaml_check.hpp"

namespace caldera {

namespace {

// " unit" of a key's row, to follow its value.
std::string u(const std::string& key) { return " " + schema::unit(key); }

bool isSand(const std::optional<Model>& model) { return model && isHencky(*model); }

}  // namespace

std::string describe(const Scene& s) {
  std::ostringstream o;
  const std::size_t D = static_cast<std::size_t>(s.dimension);
  o << "scene " << s.file << "\n";
  o << "  dimension   " << s.dimension << "\n";
  long long nodes = 1;
  std::string per_axis;
  for (std::size_t a = 0; a < D; ++a) {
    const long long n = std::llround((s.upper[a] - s.lower[a]) / s.dx) + 1;
    nodes *= n;
    per_axis += (a ? " x " : "") + std::to_string(n);
  }
  o << "  domain      " << fmt(s.lower) << " .. " << fmt(s.upper) << u("domain.upper") << ", dx " << fmt(s.dx)
    << u("domain.dx") << "\n";
  o << "  grid        " << per_axis << " = " << nodes << " nodes (at most), blocks of " << s.block_size
    << "^" << s.dimension << " nodes\n";
  o << "  kernel      " << kernelName(s.kernel) << "\n";
  if (s.has(Effect::Mechanics))
    o << "  transfer    " << (s.flip_blend > 0 ? "APIC with a FLIP part, flip_blend " + fmt(s.flip_blend) : std::string("APIC"))
      << "\n";
  const bool mechanics = s.has(Effect::Mechanics);
  o << "  time        end " << fmt(s.end_time) << u("time.end") << ", " << s.frames << " frames (every "
    << fmt(s.end_time / s.frames) << u("time.end") << "), ";
  if (mechanics)
    o << "cfl " << fmt(s.cfl) << ", dt in [" << fmt(s.dt_min) << ", " << fmt(s.dt_max) << "]" << u("time.dt_max") << "\n";
  else  // heat alone steps at heat.dt, else dt_max
    o << "dt " << fmt(s.heat.dt > 0 ? s.heat.dt : s.dt_max) << u("time.dt_max") << "\n";
  if (s.momentum_integrator == MomentumIntegration::Implicit)
    o << "  integrator  implicit (backward Euler, Newton on PETSc SNES, options -momentum_), hessian "
      << hessianFormName(s.hessian) << "; dt from the motion only\n";
  yamlcheck::Names on, off;
  for (std::size_t i = 0; i < effectNames().size(); ++i)
    (s.has(static_cast<Effect>(i)) ? on : off).push_back(effectNames()[i]);
  o << "  effects on  " << (on.empty() ? "(none)" : yamlcheck::join(on)) << "\n";
  o << "  effects off " << (off.empty() ? "(none)" : yamlcheck::join(off)) << "\n";
  if (s.has(Effect::Gravity)) o << "  gravity     " << fmt(s.gravity) << u("gravity") << "\n";

  o << "materials (" << s.materials.size() << ")\n";
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const MaterialSpec& m = s.materials[i];
    o << "  [" << i << "] " << m.name << ": " << (m.model ? modelName(*m.model) : "no mechanical model")
      << (isSand(m.model) ? " (sand)" : "")
      << ", density " << fmt(m.density) << u("materials[].density") << "\n";
    if (s.has(Effect::Mechanics))
      o << "      mu " << fmt(m.mu) << u("materials[].mu") << ", lambda " << fmt(m.lambda) << u("materials[].lambda") << "\n";
    if (m.friction_angle_deg)
      o << "      friction angle " << fmt(*m.friction_angle_deg) << u("materials[].friction_angle_deg") << ", "
        << frictionMatchName(*m.friction_match) << " match\n";
    if (m.alpha) o << "      Drucker-Prager alpha " << fmt(*m.alpha) << "\n";
    if (m.mu_of_I)
      o << "      mu(I): mu_s " << fmt(m.mu_of_I->mu_s) << ", mu_2 " << fmt(m.mu_of_I->mu_2) << ", I_0 "
        << fmt(m.mu_of_I->I_0) << ", grain diameter " << fmt(m.mu_of_I->grain_diameter) << u("materials[].grain_diameter")
        << ", grain density " << fmt(m.mu_of_I->grain_density) << u("materials[].grain_density") << "\n";
    if (m.volume_correction) o << "      volume correction: separated grains re-pack without stress\n";
    if (s.has(Effect::Heat))
      o << "      specific heat "
        << (m.tables.count("specific_heat") ? "by table" : fmt(m.specific_heat) + u("materials[].specific_heat"))
        << ", conductivity "
        << (m.tables.count("conductivity") ? "by table" : fmt(m.conductivity) + u("materials[].conductivity")) << "\n";
    if (m.expansion_coefficient)
      o << "      expansion " << fmt(*m.expansion_coefficient) << u("materials[].expansion_coefficient") << " from "
        << fmt(m.reference_temperature.value_or(0)) << u("materials[].reference_temperature") << "\n";
    if (m.taylor_quinney) o << "      Taylor-Quinney " << fmt(*m.taylor_quinney) << "\n";
    if (m.melting_temperature)
      o << "      melts at " << fmt(*m.melting_temperature) << u("materials[].melting_temperature") << ", latent heat "
        << fmt(m.latent_heat.value_or(0)) << u("materials[].latent_heat") << ", melted mu x" << fmt(m.melted_mu_factor)
        << "\n";
    for (const auto& [q, t] : m.tables)
      o << "      table " << q << ": " << t.temperature.size() << " points over " << fmt(t.temperature.front())
        << " .. " << fmt(t.temperature.back()) << u("materials[].tables.<parameter>.temperature") << "\n";
  }

  o << "bodies (" << s.bodies.size() << ")\n";
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    const BodySpec& b = s.bodies[i];
    o << "  [" << i << "] " << shapeName(b.shape) << " ";
    if (b.shape == Shape::Box) o << fmt(b.lower) << " .. " << fmt(b.upper);
    if (b.shape == Shape::Sphere) o << "center " << fmt(b.center) << " radius " << fmt(b.radius);
    if (b.shape == Shape::File) o << b.path;
    o << ", material " << b.material;
    if (b.shape != Shape::File)
      o << ", " << b.particles_per_cell << " particles/cell" << (b.jitter ? " jittered" : "");
    o << ", velocity " << fmt(b.velocity) << u("bodies[].velocity");
    if (s.has(Effect::Heat)) o << ", temperature " << fmt(b.temperature) << u("bodies[].temperature");
    o << "\n";
  }

  o << "boundaries (" << s.boundary_cells << " cells)\n";
  for (std::size_t i = 0; i < 2 * D; ++i) {
    const WallSpec& w = s.walls[i];
    std::string say;  // what the scene's effects read of the wall
    if (mechanics) say = wallTypeName(w.type) + (w.type != WallType::Sticky ? ", friction " + fmt(w.friction) : "");
    if (s.has(Effect::Heat))
      say += std::string(mechanics ? ", " : "") +
             (w.temperature ? "temperature " + fmt(*w.temperature) + u("boundaries.<wall>.temperature")
              : w.heat_flux ? "heat flux " + fmt(*w.heat_flux) + u("boundaries.<wall>.heat_flux")
                            : "insulated");
    o << "  " << wallNames()[i] << "  " << say << "\n";
  }

  if (s.has(Effect::Heat)) {
    const HeatSpec& h = s.heat;
    o << "heat\n  integrator " << heatIntegratorName(h.integrator) << ", kernel " << kernelName(h.kernel)
      << ", transfer " << heatTransferName(h.transfer);
    if (h.transfer == HeatTransfer::Blend || h.transfer == HeatTransfer::Affine) o << " (flip " << fmt(h.flip_blend) << ")";
    o << ", operator " << heatOperatorName(h.operator_type) << ", dt "
      << (h.dt > 0 ? fmt(h.dt) + u("heat.dt") : "from time step control");
    if (h.every > 0) o << ", every " << h.every << " mechanics steps";
    o << "\n";
    for (const auto& src : h.sources)
      o << "  source " << fmt(src.lower) << " .. " << fmt(src.upper) << ": " << fmt(src.power_density)
        << u("heat.sources[].power_density") << "\n";
    for (const auto& f : h.fixed)
      o << "  fixed " << fmt(f.lower) << " .. " << fmt(f.upper) << ": " << fmt(f.temperature)
        << u("heat.fixed[].temperature") << "\n";
  }

  o << "output\n  " << (s.write_output ? "writes to " + s.output_directory : std::string("writes nothing"))
    << ", checkpoint "
    << (s.checkpoint_every_frames > 0 ? "every " + std::to_string(s.checkpoint_every_frames) + " frames"
                                      : std::string("only on request"))
    << "\n";
  o << "parallel\n  partitioner " << partitionerName(s.partitioner) << ", rebalance above " << fmt(s.rebalance_threshold)
    << " (max/mean cost)\nseed " << s.seed << "\n";
  return o.str();
}

}  // namespace caldera
