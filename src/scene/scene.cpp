// Scene files: YAML in, a validated Scene with every default filled in out. Every check goes
// through yamlcheck::Field so that each error carries file:line, the key path and what is allowed;
// every key's default and range come from its row of the schema (scene/schema.hpp).
#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.hpp"
#include "scene/grid_limits.hpp"
#include "scene/material_reader.hpp"
#include "scene/number_text.hpp"
#include "scene/particle_file.hpp"
#include "scene/schema.hpp"
#include "scene/yaml_check.hpp"

namespace caldera {

using yamlcheck::Field;
using yamlcheck::Names;

namespace {

const char kAxes[] = "xyz";

int indexIn(const Names& names, const std::string& v) {
  return static_cast<int>(std::find(names.begin(), names.end(), v) - names.begin());
}

// The enum value of a choice read against its name table (the table is in enum order).
template <class E>
E parsed(const Names& names, const std::string& v) {
  return static_cast<E>(indexIn(names, v));
}
KernelOrder parsedKernel(const std::string& v) { return static_cast<KernelOrder>(1 + indexIn(kernelNames(), v)); }

// Effects that only make sense on top of others.
struct EffectNeeds {
  Effect effect;
  std::vector<Effect> needs;
};
const std::vector<EffectNeeds> kEffectNeeds = {
    {Effect::Gravity, {Effect::Mechanics}},
    {Effect::Plasticity, {Effect::Mechanics}},
    {Effect::PhaseChange, {Effect::Heat}},
    {Effect::ThermalExpansion, {Effect::Mechanics, Effect::Heat}},
    {Effect::PlasticHeating, {Effect::Plasticity, Effect::Heat}},
};

struct Box {
  Vector lower, upper;
};

class SceneReader {
 public:
  SceneReader(const Field& root, std::string file) : root_(root) { s_.file = std::move(file); }

  Scene read() {
    root_.keys(schema::keysOf(""));
    s_.dimension = std::stoi(schema::choice(root_["dimension"]));
    readEffects();
    readDomain();
    s_.kernel = parsedKernel(schema::choice(root_["kernel"]));
    checkGridLimits();
    requireEffect(root_["flip_blend"], Effect::Mechanics);
    s_.flip_blend = schema::number(root_["flip_blend"]);
    readTime();
    readGravity();
    readMaterials();
    readBodies();
    readBoundaries();
    readHeat();
    readOutput();
    return s_;
  }

 private:
  std::size_t dim() const { return static_cast<std::size_t>(s_.dimension); }

  void requireEffect(const Field& f, Effect e) const { caldera::requireEffect(f, s_, e); }

  void readEffects() {
    const Field list = root_["effects"];
    for (const Field& item : schema::items(list)) {
      const Effect e = parsed<Effect>(effectNames(), item.choice(schema::row("effects").choices));
      if (!s_.effects.insert(e).second) item.fail("listed twice");
    }
    for (const auto& rule : kEffectNeeds)
      for (Effect need : rule.needs)
        if (s_.has(rule.effect) && !s_.has(need))
          list.fail(std::string(effectName(rule.effect)) + " needs the " + effectName(need) +
                    " effect; add it to effects");
  }

  // lower/upper of a box: dimension entries each, lower < upper along every axis.
  Box readBox(const Field& f) const {
    Box b{schema::vector(f["lower"], dim()), schema::vector(f["upper"], dim())};
    for (std::size_t a = 0; a < dim(); ++a)
      if (!(b.lower[a] < b.upper[a]))
        f["upper"].fail("must exceed lower along every axis; along " + std::string(1, kAxes[a]) +
                        ": upper " + fmt(b.upper[a]) + " <= lower " + fmt(b.lower[a]));
    return b;
  }

  void requireInsideDomain(const Field& f, const Vector& lo, const Vector& hi) const {
    for (std::size_t a = 0; a < dim(); ++a) {
      const double tol = 1e-12 * (s_.upper[a] - s_.lower[a]);
      if (lo[a] < s_.lower[a] - tol || hi[a] > s_.upper[a] + tol)
        f.fail("the body spans " + fmt(lo[a]) + " .. " + fmt(hi[a]) + " along " +
               std::string(1, kAxes[a]) + ", outside the domain " + fmt(s_.lower) + " .. " +
               fmt(s_.upper));
    }
  }

  void readDomain() {
    const Field d = root_["domain"];
    d.keys(schema::keysOf("domain"));
    if (!d.present()) d.fail("missing; required: a map with " + yamlcheck::join(schema::requiredKeys("domain")));
    const Box box = readBox(d);
    s_.lower = box.lower;
    s_.upper = box.upper;
    s_.dx = schema::number(d["dx"]);
    s_.block_size = schema::integer(d["block_size"]);
    // A whole number of cells per axis, so the grid has no ambiguous last cell.
    for (std::size_t a = 0; a < dim(); ++a) {
      const double cells = (s_.upper[a] - s_.lower[a]) / s_.dx;
      if (std::fabs(cells - std::round(cells)) > 1e-6 * std::max(1.0, cells) || std::round(cells) < 1)
        d["dx"].fail("the domain extent along " + std::string(1, kAxes[a]) + " (" +
                     fmt(s_.upper[a] - s_.lower[a]) + ") is not a whole number of cells of dx (" +
                     fmt(cells) + " cells); choose dx = extent / n");
    }
  }

  // The lattice limits (scene/grid_limits.hpp): after the kernel, which sets the block size needed.
  void checkGridLimits() const {
    const Field d = root_["domain"];
    const std::string block = blockSizeProblem(s_);
    if (!block.empty()) (d.has("block_size") ? d["block_size"] : d).fail(block);
    std::string key;
    const std::string extent = domainProblem(s_, key);
    if (!extent.empty()) d[key].fail(extent);
  }

  void readTime() {
    const Field t = root_["time"];
    t.keys(schema::keysOf("time"));
    s_.end_time = schema::number(t["end"]);
    s_.frames = schema::integer(t["frames"]);
    s_.cfl = schema::number(t["cfl"]);
    s_.dt_max = schema::number(t["dt_max"]);
    s_.dt_min = schema::number(t["dt_min"]);
    if (s_.dt_min > s_.dt_max)
      t["dt_min"].fail("must not exceed dt_max (" + fmt(s_.dt_max) + "), got " + fmt(s_.dt_min));
    const Field integrator = t["integrator"], hessian = t["hessian"];
    requireEffect(integrator, Effect::Mechanics);
    s_.momentum_integrator = parsed<MomentumIntegration>(momentumIntegrationNames(), schema::choice(integrator));
    // The solve's F(v) uses the MLS gradient, which G2P's C then reproduces exactly; linear
    // B-splines take C from a remapped velocity instead (momentum_transfer.hpp).
    if (s_.momentum_integrator == MomentumIntegration::Implicit && s_.kernel == KernelOrder::Linear)
      integrator.fail("implicit needs kernel quadratic or cubic (the scene has kernel: linear)");
    if (hessian.present() && s_.momentum_integrator != MomentumIntegration::Implicit)
      hessian.fail("is used by the implicit integrator only (time.integrator: implicit)");
    s_.hessian = parsed<HessianForm>(hessianFormNames(), schema::choice(hessian));
  }

  void readGravity() {
    const Field g = root_["gravity"];
    requireEffect(g, Effect::Gravity);
    Vector standard(dim(), 0.0);
    if (s_.has(Effect::Gravity)) standard[1] = -schema::kStandardGravity;  // y is up
    s_.gravity = g.present() ? schema::vector(g, dim()) : standard;
  }

  void readMaterials() {
    for (const Field& f : schema::items(root_["materials"])) {
      MaterialSpec m = readMaterial(f, s_);
      for (const auto& other : s_.materials)
        if (other.name == m.name)
          f["name"].fail("'" + m.name + "' is already defined at line " + std::to_string(other.line));
      s_.materials.push_back(m);
    }
  }

  void readBodies() {
    Names defined;
    for (const auto& m : s_.materials) defined.push_back(m.name);
    const Names& shapes = schema::row("bodies[].shape").choices;
    Names any_shape;  // first pass catches typos even before the shape is known
    for (const auto& shape : shapes)
      for (const auto& k : schema::keysOf("bodies[]", shape))
        if (std::find(any_shape.begin(), any_shape.end(), k) == any_shape.end()) any_shape.push_back(k);

    for (const Field& f : schema::items(root_["bodies"])) {
      f.keys(any_shape);
      BodySpec b;
      b.line = f.line();
      const std::string shape = schema::choice(f["shape"]);
      b.shape = parsed<Shape>(shapes, shape);
      f.keys(schema::keysOf("bodies[]", shape));
      b.material = f["material"].choice(defined, "defined materials");
      b.material_index = indexIn(defined, b.material);
      b.velocity = f["velocity"].present() ? schema::vector(f["velocity"], dim()) : Vector(dim(), 0.0);
      bool fileTemperature = false;
      if (b.shape == Shape::Box) {
        const Box box = readBox(f);
        b.lower = box.lower;
        b.upper = box.upper;
        requireInsideDomain(f, b.lower, b.upper);
      } else if (b.shape == Shape::Sphere) {
        b.center = schema::vector(f["center"], dim());
        b.radius = schema::number(f["radius"]);
        Vector lo = b.center, hi = b.center;
        for (std::size_t a = 0; a < dim(); ++a) lo[a] -= b.radius, hi[a] += b.radius;
        requireInsideDomain(f, lo, hi);
      } else {
        fileTemperature = readParticleFile(f, b);
      }
      if (s_.has(Effect::Heat) && !fileTemperature) {
        if (b.shape == Shape::File && !f.has("temperature"))
          f["temperature"].fail("missing; required: a number >= 0, or a temperature column in the particle file");
        b.temperature = schema::requiredNumber(f["temperature"]);
      } else
        b.temperature = schema::numberOr(f["temperature"], b.temperature);
      readLattice(f, b);
      s_.bodies.push_back(b);
    }
  }

  // Particles per cell: n^D on a lattice for box and sphere; any count for a file, where it only
  // sets the default particle volume dx^D / particles_per_cell.
  void readLattice(const Field& f, BodySpec& b) const {
    const Field ppc = f["particles_per_cell"];
    b.particles_per_cell = schema::integerOr(ppc, schema::defaultParticlesPerCell(s_.dimension));
    if (b.shape == Shape::File) return;
    const long k = std::lround(std::pow(b.particles_per_cell, 1.0 / s_.dimension));
    if (std::lround(std::pow(k, s_.dimension)) != b.particles_per_cell)
      ppc.fail("must be n^" + std::to_string(s_.dimension) + " for a whole n (particles sit on an n^" +
               std::to_string(s_.dimension) + " lattice per cell), e.g. " +
               std::to_string(1L << s_.dimension) + " or " + std::to_string(std::lround(std::pow(3, s_.dimension))));
    b.jitter = schema::flag(f["jitter"]);
  }

  // Relative to the scene file's folder, so a scene and its particle files move together. The whole
  // file is validated here (caldera check sees its errors); a body key the file's columns override
  // would go unused, so it is an error. Returns whether the file gives the temperatures.
  bool readParticleFile(const Field& f, BodySpec& b) const {
    const Field p = f["path"];
    std::filesystem::path path = schema::text(p);
    if (path.is_relative()) path = std::filesystem::path(s_.file).parent_path() / path;
    b.path = path.lexically_normal().string();
    std::ifstream in(path);
    if (!std::filesystem::is_regular_file(path) || !in)
      p.fail("cannot read particle file '" + b.path +
             "' (a relative path is taken from the scene file's folder)");
    const ParticleFile file = caldera::readParticleFile(b.path, s_.dimension, s_.lower, s_.upper);
    const auto overridden = [&](const char* key, const char* columns) {
      if (f.has(key))
        f[key].fail(std::string("given, but the particle file has ") + columns +
                    ", which set every particle's value; remove one");
    };
    if (file.has("temperature")) {
      if (!s_.has(Effect::Heat))
        p.fail("the particle file has a temperature column but the heat effect is off; add heat to effects "
               "or remove the column");
      overridden("temperature", "a temperature column");
    }
    if (file.has("vx")) overridden("velocity", "velocity columns");
    if (file.has("volume")) overridden("particles_per_cell", "a volume column");
    return file.has("temperature");
  }

  WallSpec readWall(const Field& w, WallSpec wall) const {
    w.keys(schema::keysOf("boundaries.<wall>"));
    wall.type = parsed<WallType>(wallTypeNames(), schema::choiceOr(w["type"], wallTypeName(wall.type)));
    wall.friction = schema::numberOr(w["friction"], wall.friction);
    const Field t = w["temperature"], q = w["heat_flux"];
    requireEffect(t, Effect::Heat);
    requireEffect(q, Effect::Heat);
    if (t.present() && q.present()) q.fail("give temperature or heat_flux on a wall, not both");
    if (t.present() || q.present()) {  // replaces the inherited heat condition
      wall.temperature = schema::maybeNumber(t);
      wall.heat_flux = schema::maybeNumber(q);
    }
    return wall;
  }

  void readBoundaries() {
    const Field b = root_["boundaries"];
    const Names& faces = wallNames();
    Names allowed;  // the keys of boundaries without the faces a 2D scene lacks
    for (const auto& k : schema::keysOf("boundaries"))
      if (std::find(faces.begin() + 2 * s_.dimension, faces.end(), k) == faces.end()) allowed.push_back(k);
    for (std::size_t i = 2 * dim(); i < faces.size(); ++i)
      if (b.has(faces[i])) b[faces[i]].fail("a z wall exists only when dimension is 3");
    b.keys(allowed);
    const WallSpec fallback = readWall(b["default"], WallSpec());  // WallSpec's initialisers: the schema's defaults
    s_.walls.fill(fallback);
    // A sticky wall does not slip: a friction it gives, or a default's that no wall takes, would be ignored.
    bool inherited = false;  // some slip or separating wall takes the default's friction
    for (std::size_t i = 0; i < 2 * dim(); ++i) {
      const Field w = b[faces[i]];
      s_.walls[i] = readWall(w, fallback);
      if (s_.walls[i].type == WallType::Sticky && w.has("friction"))
        w["friction"].fail("a sticky wall takes no friction (it does not slip); friction is for slip and separating walls");
      inherited |= s_.walls[i].type != WallType::Sticky && !w.has("friction");
    }
    if (b["default"].has("friction") && !inherited)
      b["default"]["friction"].fail("no wall takes this friction: every wall is sticky or gives its own; remove it");
    // Default: the kernel's support (2, 3, 4 nodes), so a particle up to a kernel radius past the wall
    // plane still has its stencil inside the lattice.
    s_.boundary_cells = schema::integerOr(b["cells"], kernelSupport(s_.kernel));
  }

  void readHeat() {
    const Field h = root_["heat"];
    requireEffect(h, Effect::Heat);
    h.keys(schema::keysOf("heat"));
    HeatSpec& heat = s_.heat;
    heat.integrator = parsed<HeatIntegrator>(heatIntegratorNames(), schema::choice(h["integrator"]));
    // BDF2's history term does not conserve the enthalpy when the thermal mass follows c(theta).
    if (heat.integrator == HeatIntegrator::BDF2)
      for (const auto& m : s_.materials)
        if (m.tables.count("specific_heat"))
          h["integrator"].fail("bdf2 is not supported with a specific_heat table (material '" + m.name + "', line " +
                               std::to_string(m.line) + "): its two-step history does not conserve the enthalpy when "
                               "c changes with temperature; use backward_euler or crank_nicolson");
    // The heat stencil must lie inside the grid's (activated for `kernel`): order <= kernel's.
    heat.kernel = parsedKernel(schema::choice(h["kernel"]));
    if (heat.kernel > s_.kernel)
      h["kernel"].fail("must not be wider than kernel (" + std::string(kernelName(s_.kernel)) +
                       "): the grid is activated for that kernel's stencil");
    heat.transfer = parsed<HeatTransfer>(heatTransferNames(), schema::choice(h["transfer"]));
    heat.flip_blend = schema::number(h["flip_blend"]);
    heat.operator_type = parsed<HeatOperator>(heatOperatorNames(), schema::choice(h["operator"]));
    heat.dt = schema::number(h["dt"]);
    const Field every = h["every"];
    // Not given: 0, and the Simulation takes the default (schema::kDefaultHeatEvery) unless dt is given.
    heat.every = schema::integerOr(every, 0);
    if (every.present() && h["dt"].present()) every.fail("give heat.every or heat.dt, not both");
    if (every.present() && !s_.has(Effect::Mechanics))
      every.fail("heat.every needs the mechanics effect; a heat-only scene steps with heat.dt");
    for (const Field& f : schema::items(h["sources"])) {
      f.keys(schema::keysOf("heat.sources[]"));
      const Box box = readBox(f);
      heat.sources.push_back({box.lower, box.upper, schema::number(f["power_density"])});
    }
    for (const Field& f : schema::items(h["fixed"])) {
      f.keys(schema::keysOf("heat.fixed[]"));
      const Box box = readBox(f);
      heat.fixed.push_back({box.lower, box.upper, schema::number(f["temperature"])});
    }
  }

  void readOutput() {
    const Field o = root_["output"];
    o.keys(schema::keysOf("output"));
    s_.output_directory = schema::text(o["directory"]);
    s_.write_output = schema::flag(o["write"]);
    s_.checkpoint_every_frames = schema::integer(o["checkpoint_every_frames"]);
    const Field p = root_["parallel"];
    p.keys(schema::keysOf("parallel"));
    s_.partitioner = parsed<Partitioner>(partitionerNames(), schema::choice(p["partitioner"]));
    s_.rebalance_threshold = schema::number(p["rebalance_threshold"]);
    s_.seed = static_cast<unsigned>(schema::integer(root_["seed"]));
  }

  const Field root_;
  Scene s_;
};

}  // namespace

Scene parseScene(const std::string& yaml, const std::string& name) {
  YAML::Node doc;
  try {
    doc = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    yamlcheck::fail(name, e.mark.line >= 0 ? e.mark.line + 1 : 1, "", "YAML syntax error: " + e.msg);
  }
  try {
    Scene scene = SceneReader(Field::root(doc, name), name).read();
    scene.text = yaml;
    return scene;
  } catch (const YAML::Exception& e) {  // a check we missed must still say where
    yamlcheck::fail(name, e.mark.line >= 0 ? e.mark.line + 1 : 1, "", e.msg);
  }
}

Scene loadScene(const std::string& path) {
  std::ifstream in(path);
  if (!std::filesystem::is_regular_file(path) || !in)
    throw InputError(path + ": cannot read the scene file (missing, not a file, or not readable)");
  std::stringstream text;
  text << in.rdbuf();
  return parseScene(text.str(), path);
}

}  // namespace caldera
