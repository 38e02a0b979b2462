// Scene files: YAML in, a validated Scene with every default filled in out. Every check goes
// through yamlcheck::Field so that each error carries file:line, the key path and what is allowed.
#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.hpp"
#include "scene/grid_limits.hpp"
#include "scene/particle_file.hpp"
#include "scene/yaml_check.hpp"

namespace caldera {

using yamlcheck::Field;
using yamlcheck::Names;
using yamlcheck::Range;
using yamlcheck::atLeast;
using yamlcheck::interval;
using yamlcheck::positive;

namespace {

const Names kWallNames = {"x_lower", "x_upper", "y_lower", "y_upper", "z_lower", "z_upper"};
const Names kTableNames = {"mu", "lambda", "friction_angle_deg", "conductivity", "specific_heat"};
const Names kBodyCommonKeys = {"shape", "material", "velocity", "temperature", "particles_per_cell"};
const char kAxes[] = "xyz";

SceneSchema buildSchema() {
  SceneSchema s;
  s.keys[""] = {"dimension", "domain", "kernel", "flip_blend", "time", "gravity", "effects", "materials",
                "bodies", "boundaries", "heat", "output", "parallel", "seed"};
  s.keys["domain"] = {"lower", "upper", "dx", "block_size"};
  s.keys["time"] = {"end", "frames", "cfl", "dt_max", "dt_min", "integrator", "hessian"};
  s.keys["materials[]"] = {"name", "model", "density", "youngs_modulus", "poisson_ratio", "mu",
                           "lambda", "friction_angle_deg", "friction_match", "alpha", "friction_law", "mu_s", "mu_2",
                           "I_0", "grain_diameter", "grain_density", "volume_correction", "specific_heat",
                           "conductivity", "expansion_coefficient", "reference_temperature",
                           "taylor_quinney", "melting_temperature", "latent_heat",
                           "melted_mu_factor", "tables"};
  s.keys["materials[].tables"] = kTableNames;
  s.keys["materials[].tables.*"] = {"temperature", "value"};
  auto body = [&](Names specific) {
    Names k = kBodyCommonKeys;
    k.insert(k.end(), specific.begin(), specific.end());
    return k;
  };
  s.keys["bodies[] box"] = body({"lower", "upper", "jitter"});
  s.keys["bodies[] sphere"] = body({"center", "radius", "jitter"});
  s.keys["bodies[] file"] = body({"path"});
  Names boundaries = {"default"};
  boundaries.insert(boundaries.end(), kWallNames.begin(), kWallNames.end());
  boundaries.push_back("cells");
  s.keys["boundaries"] = boundaries;
  s.keys["boundaries.*"] = {"type", "friction", "temperature", "heat_flux"};
  s.keys["heat"] = {"integrator", "kernel", "transfer", "flip_blend", "operator", "dt", "every", "sources", "fixed"};
  s.keys["heat.sources[]"] = {"lower", "upper", "power_density"};
  s.keys["heat.fixed[]"] = {"lower", "upper", "temperature"};
  s.keys["output"] = {"directory", "write", "checkpoint_every_frames"};
  s.keys["parallel"] = {"partitioner", "rebalance_threshold"};

  s.choices["dimension"] = {"2", "3"};
  s.choices["kernel"] = {"linear", "quadratic", "cubic"};  // order = KernelOrder - 1
  s.choices["effects[]"] = effectNames();
  s.choices["materials[].model"] = modelNames();
  s.choices["materials[].friction_match"] = frictionMatchNames();  // by dimension: frictionMatchNames(d)
  s.choices["materials[].friction_law"] = frictionLawNames();
  s.choices["bodies[].shape"] = shapeNames();
  s.choices["boundaries.*.type"] = {"sticky", "slip", "separating"};  // order = WallType
  s.choices["heat.integrator"] = heatIntegratorNames();
  s.choices["heat.kernel"] = {"linear", "quadratic", "cubic"};  // order = KernelOrder - 1
  s.choices["heat.transfer"] = heatTransferNames();
  s.choices["heat.operator"] = heatOperatorNames();
  s.choices["parallel.partitioner"] = partitionerNames();
  s.choices["time.integrator"] = momentumIntegrationNames();
  s.choices["time.hessian"] = hessianFormNames();
  return s;
}

const Names& keysOf(const std::string& section) { return sceneSchema().keys.at(section); }
const Names& choicesOf(const std::string& key) { return sceneSchema().choices.at(key); }

int indexIn(const Names& names, const std::string& v) {
  return static_cast<int>(std::find(names.begin(), names.end(), v) - names.begin());
}

// The enum value of a choice read against its name table (the table is in enum order).
template <class E>
E parsed(const Names& names, const std::string& v) {
  return static_cast<E>(indexIn(names, v));
}
template <class E>
const char* nameIn(const Names& names, E e) {
  return names.at(static_cast<std::size_t>(e)).c_str();
}

// Ranges of the numeric material keys; tables of a quantity obey the same range.
const std::map<std::string, Range>& materialRanges() {
  static const std::map<std::string, Range> r = {
      {"density", positive()},
      {"youngs_modulus", positive()},
      {"poisson_ratio", interval(0, 0.5, false, true)},
      {"mu", positive()},
      {"lambda", atLeast(0)},
      {"friction_angle_deg", interval(0, 90, false, true)},
      {"alpha", atLeast(0)},
      {"mu_s", atLeast(0)},
      {"mu_2", atLeast(0)},
      {"I_0", positive()},
      {"grain_diameter", positive()},
      {"grain_density", positive()},
      {"specific_heat", positive()},
      {"conductivity", positive()},
      {"expansion_coefficient", yamlcheck::anyNumber()},
      {"reference_temperature", positive()},
      {"taylor_quinney", interval(0, 1, false, false)},
      {"melting_temperature", positive()},
      {"latent_heat", positive()},
      {"melted_mu_factor", interval(0, 1, true, false)},
  };
  return r;
}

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

const Names kMuOfIKeys = {"mu_s", "mu_2", "I_0", "grain_diameter", "grain_density"};

// Material parameters each effect needs: one of the alternative key sets, complete.
struct MaterialNeeds {
  Effect effect;
  bool sand_only;
  std::vector<Names> alternatives;
};
const std::vector<MaterialNeeds> kMaterialNeeds = {
    {Effect::Mechanics, false, {{"youngs_modulus", "poisson_ratio"}, {"mu", "lambda"}}},
    {Effect::Plasticity, true, {{"friction_angle_deg"}, {"alpha"}, kMuOfIKeys}},
    {Effect::Heat, false, {{"specific_heat", "conductivity"}}},
    {Effect::ThermalExpansion, false, {{"expansion_coefficient", "reference_temperature"}}},
    {Effect::PhaseChange, false, {{"melting_temperature", "latent_heat"}}},
    {Effect::PlasticHeating, true, {{"taylor_quinney"}}},
};

bool isSand(const std::optional<Model>& model) { return model && isHencky(*model); }

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string fmt(const Vector& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(v[i]);
  return out + "]";
}

struct Box {
  Vector lower, upper;
};

class SceneReader {
 public:
  SceneReader(const Field& root, std::string file) : root_(root) { s_.file = std::move(file); }

  Scene read() {
    root_.keys(keysOf(""));
    s_.dimension = std::stoi(root_["dimension"].choice(choicesOf("dimension")));
    readEffects();
    readDomain();
    s_.kernel = static_cast<KernelOrder>(
        1 + indexIn(choicesOf("kernel"), root_["kernel"].choice(choicesOf("kernel").at(static_cast<int>(s_.kernel) - 1), choicesOf("kernel"))));
    checkGridLimits();
    requireEffect(root_["flip_blend"], Effect::Mechanics);
    s_.flip_blend = root_["flip_blend"].number(s_.flip_blend, interval(0, 1, false, false));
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

  // A key that belongs to an effect the scene does not enable is a mistake, not a no-op.
  void requireEffect(const Field& f, Effect e) const {
    if (f.present() && !s_.has(e))
      f.fail(std::string("given but the ") + effectName(e) + " effect is off; add " +
             effectName(e) + " to effects or remove this key");
  }

  void readEffects() {
    const Field list = root_["effects"];
    for (const Field& item : list.items(1)) {
      const Effect e = static_cast<Effect>(indexIn(effectNames(), item.choice(effectNames())));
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
    Box b{f["lower"].vector(dim()), f["upper"].vector(dim())};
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
    d.keys(keysOf("domain"));
    if (!d.present()) d.fail("missing; required: a map with lower, upper, dx");
    const Box box = readBox(d);
    s_.lower = box.lower;
    s_.upper = box.upper;
    s_.dx = d["dx"].number(positive());
    s_.block_size = d["block_size"].integer(s_.block_size, interval(1, 64, false, false));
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
    t.keys(keysOf("time"));
    s_.end_time = t["end"].number(positive());
    s_.frames = t["frames"].integer(s_.frames, atLeast(1));
    s_.cfl = t["cfl"].number(s_.cfl, interval(0, 1, true, false));
    s_.dt_max = t["dt_max"].number(s_.dt_max, positive());
    s_.dt_min = t["dt_min"].number(s_.dt_min, positive());
    if (s_.dt_min > s_.dt_max)
      t["dt_min"].fail("must not exceed dt_max (" + fmt(s_.dt_max) + "), got " + fmt(s_.dt_min));
    const Field integrator = t["integrator"], hessian = t["hessian"];
    requireEffect(integrator, Effect::Mechanics);
    s_.momentum_integrator = parsed<MomentumIntegration>(
        momentumIntegrationNames(), integrator.choice(momentumIntegrationName(s_.momentum_integrator), momentumIntegrationNames()));
    // The solve's F(v) uses the MLS gradient, which G2P's C then reproduces exactly; linear
    // B-splines take C from a remapped velocity instead (momentum_transfer.hpp).
    if (s_.momentum_integrator == MomentumIntegration::Implicit && s_.kernel == KernelOrder::Linear)
      integrator.fail("implicit needs kernel quadratic or cubic (the scene has kernel: linear)");
    if (hessian.present() && s_.momentum_integrator != MomentumIntegration::Implicit)
      hessian.fail("is used by the implicit integrator only (time.integrator: implicit)");
    s_.hessian = parsed<HessianForm>(hessianFormNames(), hessian.choice(hessianFormName(s_.hessian), hessianFormNames()));
  }

  void readGravity() {
    const Field g = root_["gravity"];
    requireEffect(g, Effect::Gravity);
    Vector standard(dim(), 0.0);
    if (s_.has(Effect::Gravity)) standard[1] = -9.81;  // y is up
    s_.gravity = g.present() ? g.vector(dim()) : standard;
  }

  void readMaterials() {
    for (const Field& f : root_["materials"].items(1)) {
      MaterialSpec m = readMaterial(f);
      for (const auto& other : s_.materials)
        if (other.name == m.name)
          f["name"].fail("'" + m.name + "' is already defined at line " + std::to_string(other.line));
      s_.materials.push_back(m);
    }
  }

  Table readTable(const Field& t, const std::string& quantity) const {
    t.keys(keysOf("materials[].tables.*"));
    Table table{t["temperature"].numbers(2, positive()),
                t["value"].numbers(2, materialRanges().at(quantity))};
    if (table.value.size() != table.temperature.size())
      t["value"].fail("has " + std::to_string(table.value.size()) + " entries but temperature has " +
                      std::to_string(table.temperature.size()));
    for (std::size_t i = 1; i < table.temperature.size(); ++i)
      if (!(table.temperature[i] > table.temperature[i - 1]))
        t["temperature"].items()[i].fail("temperatures must increase strictly");
    return table;
  }

  MaterialSpec readMaterial(const Field& f) const {
    f.keys(keysOf("materials[]"));
    MaterialSpec m;
    m.line = f.line();
    m.name = f["name"].text();
    const Field model = f["model"];  // a heat-only scene has no use for a mechanical model
    if (s_.has(Effect::Mechanics) || model.present())
      m.model = parsed<Model>(modelNames(), model.choice(modelNames()));
    if (isSand(m.model) && !s_.has(Effect::Mechanics))
      model.fail(std::string("'") + modelName(*m.model) + "' is a sand model (" + henckyModelNames(", ") +
                 ") and needs the mechanics effect");
    m.density = f["density"].number(materialRanges().at("density"));
    std::map<std::string, std::optional<double>> v;
    for (const auto& [key, range] : materialRanges()) v[key] = f[key].maybeNumber(range);

    const Field tables = f["tables"];
    tables.keys(kTableNames);
    for (const auto& q : kTableNames)
      if (tables.has(q)) m.tables[q] = readTable(tables[q], q);

    // A parameter is given by its key or by a table of it.
    auto keyed = [&](const std::string& k) { return v.at(k).has_value(); };
    auto given = [&](const std::string& k) { return keyed(k) || m.tables.count(k) > 0; };
    checkAlternatives(f, m, keyed, given);
    if (s_.has(Effect::Heat)) checkHeatTables(f, m, keyed);

    // A table's first value stands in where one constant is needed (e.g. a time step estimate).
    auto constant = [&](const std::string& k) {
      return v.at(k) ? v.at(k) : m.tables.count(k) ? std::optional<double>(m.tables.at(k).value[0])
                                                   : std::nullopt;
    };
    if (v["youngs_modulus"]) {  // plane-strain / 3D Lame parameters
      const double E = *v["youngs_modulus"], nu = *v["poisson_ratio"];
      m.mu = E / (2 * (1 + nu));
      m.lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
    } else {
      m.mu = constant("mu").value_or(0);
      m.lambda = constant("lambda").value_or(0);
    }
    m.friction_angle_deg = constant("friction_angle_deg");
    m.alpha = v["alpha"];
    readFrictionMatch(f, m);
    readFrictionLaw(f, m, v);
    readVolumeCorrection(f, m);
    m.specific_heat = constant("specific_heat").value_or(0);
    m.conductivity = constant("conductivity").value_or(0);
    m.expansion_coefficient = v["expansion_coefficient"];
    m.reference_temperature = v["reference_temperature"];
    m.taylor_quinney = v["taylor_quinney"];
    m.melting_temperature = v["melting_temperature"];
    m.latent_heat = v["latent_heat"];
    m.melted_mu_factor = v["melted_mu_factor"].value_or(m.melted_mu_factor);
    return m;
  }

  // Heat takes conductivity and specific_heat from their tables at each particle's temperature
  // (docs/heat.md, "Temperature tables"), so a constant beside a table would not be used.
  // Plastic heating and phase change turn energy into temperature with one constant c.
  void checkHeatTables(const Field& f, const MaterialSpec& m, const std::function<bool(const std::string&)>& keyed) const {
    for (const std::string q : {"conductivity", "specific_heat"})
      if (m.tables.count(q) && keyed(q))
        f[q].fail("give " + q + " or tables." + q + ", not both: heat uses the table at each particle's temperature");
    if (!m.tables.count("specific_heat")) return;
    for (const Effect e : {Effect::PlasticHeating, Effect::PhaseChange})
      if (s_.has(e))
        f["tables"]["specific_heat"].fail(std::string("a specific_heat table is not supported with ") + effectName(e) +
                                          ", which uses a constant specific heat; give specific_heat instead");
  }

  // Only with a friction angle (alpha is already a Drucker–Prager coefficient), and only a match
  // that makes sense in the scene's dimension.
  void readFrictionMatch(const Field& f, MaterialSpec& m) const {
    const Field match = f["friction_match"];
    if (match.present() && m.alpha) match.fail("given with alpha; alpha is the Drucker-Prager coefficient itself, "
                                               "remove one");
    if (match.present() && !m.friction_angle_deg) match.fail("needs friction_angle_deg (the angle it matches)");
    if (!m.friction_angle_deg) return;
    const Names allowed = frictionMatchNames(s_.dimension);
    m.friction_match = match.present() ? parsed<FrictionMatch>(frictionMatchNames(), match.choice(allowed))
                                       : defaultFrictionMatch(s_.dimension);
  }

  // mu_of_I takes its five parameters (complete: checkAlternatives) and no constant friction, not
  // even a table of the angle; the parameters without mu_of_I would go unused.
  void readFrictionLaw(const Field& f, MaterialSpec& m, const std::map<std::string, std::optional<double>>& v) const {
    const Field law = f["friction_law"];
    const bool rate = law.choice(frictionLawNames()[0], frictionLawNames()) == "mu_of_I";
    const bool any = std::any_of(kMuOfIKeys.begin(), kMuOfIKeys.end(), [&](const std::string& k) { return v.at(k).has_value(); });
    if (!rate) {
      for (const auto& k : kMuOfIKeys)
        if (v.at(k)) f[k].fail("given but friction_law is constant; add friction_law: mu_of_I or remove this key");
      return;
    }
    if (!isSand(m.model)) law.fail(std::string("mu_of_I is for the sand models (") + henckyModelNames(", ") + ")");
    requireEffect(law, Effect::Plasticity);
    if (m.tables.count("friction_angle_deg"))
      f["tables"]["friction_angle_deg"].fail("a friction angle table does not apply with friction_law: mu_of_I");
    if (!any) {  // checkAlternatives has seen no friction at all only without plasticity
      Names missing;
      for (const auto& k : kMuOfIKeys) missing.push_back(f.path() + "." + k);
      yamlcheck::fail(f.file(), f.line(), yamlcheck::join(missing), "missing for material '" + m.name + "'; mu_of_I needs them");
    }
    if (v.at("friction_angle_deg") || v.at("alpha"))
      f[v.at("alpha") ? "alpha" : "friction_angle_deg"].fail("given with friction_law: mu_of_I, which sets the friction");
    MuOfIParameters r{*v.at("mu_s"), *v.at("mu_2"), *v.at("I_0"), *v.at("grain_diameter"), *v.at("grain_density")};
    if (!(r.mu_2 >= r.mu_s)) f["mu_2"].fail("must be >= mu_s (" + fmt(r.mu_s) + "), got " + fmt(r.mu_2));
    m.mu_of_I = r;
  }

  // A sand material's plastic flow; only where the scene's plasticity runs it.
  void readVolumeCorrection(const Field& f, MaterialSpec& m) const {
    const Field vc = f["volume_correction"];
    m.volume_correction = vc.flag(false);
    if (!vc.present()) return;
    if (!isSand(m.model)) vc.fail(std::string("is for the sand models (") + henckyModelNames(", ") + ")");
    requireEffect(vc, Effect::Plasticity);
  }

  // Parameter sets: never two alternatives at once (by key; a table may accompany either), never
  // half of one, and complete for every enabled effect that needs them.
  void checkAlternatives(const Field& f, const MaterialSpec& m,
                         const std::function<bool(const std::string&)>& keyed,
                         const std::function<bool(const std::string&)>& given) const {
    for (const auto& rule : kMaterialNeeds) {
      const auto count = [](const Names& keys, const std::function<bool(const std::string&)>& has) {
        return static_cast<std::size_t>(std::count_if(keys.begin(), keys.end(), has));
      };
      int started = 0;
      std::size_t best = 0;
      for (std::size_t i = 0; i < rule.alternatives.size(); ++i) {
        if (count(rule.alternatives[i], keyed) > 0 && ++started > 1)
          f[rule.alternatives[i][0]].fail("give " + alternativesText(rule) + ", not several");
        if (count(rule.alternatives[i], given) > count(rule.alternatives[best], given)) best = i;
      }
      const Names& keys = rule.alternatives[best];
      const std::size_t have = count(keys, given);
      const bool needed = s_.has(rule.effect) && (!rule.sand_only || isSand(m.model));
      if (have == keys.size() || (have == 0 && !needed)) continue;
      Names missing;
      for (const auto& k : keys)
        if (!given(k)) missing.push_back(f.path() + "." + k);
      const std::string why = needed ? std::string("the ") + effectName(rule.effect) + " effect needs "
                                     : std::string("these come as a set: ");
      yamlcheck::fail(f.file(), f.line(), yamlcheck::join(missing),
                      "missing for material '" + m.name + "'; " + why + alternativesText(rule));
    }
  }

  static std::string alternativesText(const MaterialNeeds& rule) {
    Names sets;
    for (const auto& keys : rule.alternatives) sets.push_back(yamlcheck::join(keys, " and "));
    return yamlcheck::join(sets, ", or ");
  }

  void readBodies() {
    Names defined;
    for (const auto& m : s_.materials) defined.push_back(m.name);
    const Names& shapes = choicesOf("bodies[].shape");
    Names any_shape;  // first pass catches typos even before the shape is known
    for (const auto& shape : shapes)
      for (const auto& k : keysOf("bodies[] " + shape))
        if (std::find(any_shape.begin(), any_shape.end(), k) == any_shape.end()) any_shape.push_back(k);

    for (const Field& f : root_["bodies"].items(1)) {
      f.keys(any_shape);
      BodySpec b;
      b.line = f.line();
      const std::string shape = f["shape"].choice(shapes);
      b.shape = parsed<Shape>(shapes, shape);
      f.keys(keysOf("bodies[] " + shape));
      b.material = f["material"].choice(defined, "defined materials");
      b.material_index = indexIn(defined, b.material);
      b.velocity = f["velocity"].present() ? f["velocity"].vector(dim()) : Vector(dim(), 0.0);
      bool fileTemperature = false;
      if (b.shape == Shape::Box) {
        const Box box = readBox(f);
        b.lower = box.lower;
        b.upper = box.upper;
        requireInsideDomain(f, b.lower, b.upper);
      } else if (b.shape == Shape::Sphere) {
        b.center = f["center"].vector(dim());
        b.radius = f["radius"].number(positive());
        Vector lo = b.center, hi = b.center;
        for (std::size_t a = 0; a < dim(); ++a) lo[a] -= b.radius, hi[a] += b.radius;
        requireInsideDomain(f, lo, hi);
      } else {
        fileTemperature = readParticleFile(f, b);
      }
      if (s_.has(Effect::Heat) && !fileTemperature) {
        if (b.shape == Shape::File && !f.has("temperature"))
          f["temperature"].fail("missing; required: a number >= 0, or a temperature column in the particle file");
        b.temperature = f["temperature"].number(atLeast(0));
      } else
        b.temperature = f["temperature"].number(b.temperature, atLeast(0));
      readLattice(f, b);
      s_.bodies.push_back(b);
    }
  }

  // Particles per cell: n^D on a lattice for box and sphere; any count for a file, where it only
  // sets the default particle volume dx^D / particles_per_cell.
  void readLattice(const Field& f, BodySpec& b) const {
    const Field ppc = f["particles_per_cell"];
    b.particles_per_cell = ppc.integer(1 << s_.dimension, atLeast(1));
    if (b.shape == Shape::File) return;
    const long k = std::lround(std::pow(b.particles_per_cell, 1.0 / s_.dimension));
    if (std::lround(std::pow(k, s_.dimension)) != b.particles_per_cell)
      ppc.fail("must be n^" + std::to_string(s_.dimension) + " for a whole n (particles sit on an n^" +
               std::to_string(s_.dimension) + " lattice per cell), e.g. " +
               std::to_string(1L << s_.dimension) + " or " + std::to_string(std::lround(std::pow(3, s_.dimension))));
    b.jitter = f["jitter"].flag(false);
  }

  // Relative to the scene file's folder, so a scene and its particle files move together. The whole
  // file is validated here (caldera check sees its errors); a body key the file's columns override
  // would go unused, so it is an error. Returns whether the file gives the temperatures.
  bool readParticleFile(const Field& f, BodySpec& b) const {
    const Field p = f["path"];
    std::filesystem::path path = p.text();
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
    w.keys(keysOf("boundaries.*"));
    const Names& types = choicesOf("boundaries.*.type");
    if (w.has("type")) wall.type = static_cast<WallType>(indexIn(types, w["type"].choice(types)));
    wall.friction = w["friction"].number(wall.friction, atLeast(0));
    const Field t = w["temperature"], q = w["heat_flux"];
    requireEffect(t, Effect::Heat);
    requireEffect(q, Effect::Heat);
    if (t.present() && q.present()) q.fail("give temperature or heat_flux on a wall, not both");
    if (t.present() || q.present()) {  // replaces the inherited heat condition
      wall.temperature = t.maybeNumber(positive());
      wall.heat_flux = q.maybeNumber();
    }
    return wall;
  }

  void readBoundaries() {
    const Field b = root_["boundaries"];
    Names allowed = {"default", "cells"};
    allowed.insert(allowed.begin() + 1, kWallNames.begin(), kWallNames.begin() + 2 * s_.dimension);
    for (std::size_t i = 2 * dim(); i < kWallNames.size(); ++i)
      if (b.has(kWallNames[i])) b[kWallNames[i]].fail("a z wall exists only when dimension is 3");
    b.keys(allowed);
    const WallSpec fallback = readWall(b["default"], WallSpec());
    s_.walls.fill(fallback);
    // A sticky wall does not slip: a friction it gives, or a default's that no wall takes, would be ignored.
    bool inherited = false;  // some slip or separating wall takes the default's friction
    for (std::size_t i = 0; i < 2 * dim(); ++i) {
      const Field w = b[kWallNames[i]];
      s_.walls[i] = readWall(w, fallback);
      if (s_.walls[i].type == WallType::Sticky && w.has("friction"))
        w["friction"].fail("a sticky wall takes no friction (it does not slip); friction is for slip and separating walls");
      inherited |= s_.walls[i].type != WallType::Sticky && !w.has("friction");
    }
    if (b["default"].has("friction") && !inherited)
      b["default"]["friction"].fail("no wall takes this friction: every wall is sticky or gives its own; remove it");
    // Default: the kernel's support (2, 3, 4 nodes), so a particle up to a kernel radius past the wall
    // plane still has its stencil inside the lattice.
    s_.boundary_cells = b["cells"].integer(kernelSupport(s_.kernel), interval(1, 64, false, false));
  }

  void readHeat() {
    const Field h = root_["heat"];
    requireEffect(h, Effect::Heat);
    h.keys(keysOf("heat"));
    HeatSpec& heat = s_.heat;
    heat.integrator = parsed<HeatIntegrator>(
        heatIntegratorNames(), h["integrator"].choice(heatIntegratorName(heat.integrator), heatIntegratorNames()));
    // BDF2's history term does not conserve the enthalpy when the thermal mass follows c(theta).
    if (heat.integrator == HeatIntegrator::BDF2)
      for (const auto& m : s_.materials)
        if (m.tables.count("specific_heat"))
          h["integrator"].fail("bdf2 is not supported with a specific_heat table (material '" + m.name + "', line " +
                               std::to_string(m.line) + "): its two-step history does not conserve the enthalpy when "
                               "c changes with temperature; use backward_euler or crank_nicolson");
    // The heat stencil must lie inside the grid's (activated for `kernel`): order <= kernel's.
    heat.kernel = static_cast<KernelOrder>(
        1 + indexIn(choicesOf("heat.kernel"), h["kernel"].choice(choicesOf("heat.kernel").at(static_cast<int>(heat.kernel) - 1), choicesOf("heat.kernel"))));
    if (heat.kernel > s_.kernel)
      h["kernel"].fail("must not be wider than kernel (" + choicesOf("kernel").at(static_cast<int>(s_.kernel) - 1) +
                       "): the grid is activated for that kernel's stencil");
    heat.transfer = parsed<HeatTransfer>(
        heatTransferNames(), h["transfer"].choice(heatTransferName(heat.transfer), heatTransferNames()));
    heat.flip_blend = h["flip_blend"].number(heat.flip_blend, interval(0, 1, false, false));
    heat.operator_type = parsed<HeatOperator>(
        heatOperatorNames(), h["operator"].choice(heatOperatorName(heat.operator_type), heatOperatorNames()));
    heat.dt = h["dt"].number(heat.dt, atLeast(0));
    const Field every = h["every"];
    heat.every = every.integer(heat.every, atLeast(1));  // 0 (the default): not given
    if (every.present() && h["dt"].present()) every.fail("give heat.every or heat.dt, not both");
    if (every.present() && !s_.has(Effect::Mechanics))
      every.fail("heat.every needs the mechanics effect; a heat-only scene steps with heat.dt");
    for (const Field& f : h["sources"].items()) {
      f.keys(keysOf("heat.sources[]"));
      const Box box = readBox(f);
      heat.sources.push_back({box.lower, box.upper, f["power_density"].number()});
    }
    for (const Field& f : h["fixed"].items()) {
      f.keys(keysOf("heat.fixed[]"));
      const Box box = readBox(f);
      heat.fixed.push_back({box.lower, box.upper, f["temperature"].number(positive())});
    }
  }

  void readOutput() {
    const Field o = root_["output"];
    o.keys(keysOf("output"));
    s_.output_directory = o["directory"].text(s_.output_directory);
    s_.write_output = o["write"].flag(s_.write_output);
    s_.checkpoint_every_frames =
        o["checkpoint_every_frames"].integer(s_.checkpoint_every_frames, atLeast(0));
    const Field p = root_["parallel"];
    p.keys(keysOf("parallel"));
    s_.partitioner = parsed<Partitioner>(
        partitionerNames(), p["partitioner"].choice(partitionerName(s_.partitioner), partitionerNames()));
    s_.rebalance_threshold = p["rebalance_threshold"].number(s_.rebalance_threshold, atLeast(1));
    s_.seed = static_cast<unsigned>(root_["seed"].integer(static_cast<int>(s_.seed), atLeast(0)));
  }

  const Field root_;
  Scene s_;
};

}  // namespace

const char* effectName(Effect e) { return effectNames().at(static_cast<std::size_t>(e)).c_str(); }

const std::vector<std::string>& effectNames() {
  static const std::vector<std::string> names = {"mechanics",         "gravity",        "plasticity",
                                                 "heat",              "phase_change",   "thermal_expansion",
                                                 "plastic_heating"};
  return names;
}

const std::vector<std::string>& modelNames() {
  static const std::vector<std::string> names = {"fixed_corotated", "neo_hookean", "stvk_hencky", "quartic",
                                                 "unilateral_quartic"};
  return names;
}
const char* modelName(Model m) { return nameIn(modelNames(), m); }

Model parseHenckyModel(const std::string& name) {
  const auto& names = modelNames();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (name == names[i] && isHencky(static_cast<Model>(i))) return static_cast<Model>(i);
  throw InputError("unknown plastic model '" + name + "' (allowed: " + henckyModelNames(", ") + ")");
}

std::string henckyModelNames(const std::string& separator) {
  std::string s;
  for (std::size_t i = 0; i < modelNames().size(); ++i)
    if (isHencky(static_cast<Model>(i))) s += (s.empty() ? "" : separator) + modelNames()[i];
  return s;
}

const std::vector<std::string>& frictionLawNames() {
  static const std::vector<std::string> names = {"constant", "mu_of_I"};
  return names;
}

const std::vector<std::string>& frictionMatchNames() {
  static const std::vector<std::string> names = {"plane_strain", "compression", "extension", "inscribed"};
  return names;
}
const char* frictionMatchName(FrictionMatch m) { return nameIn(frictionMatchNames(), m); }
std::vector<std::string> frictionMatchNames(int dimension) {
  if (dimension == 2) return {frictionMatchName(FrictionMatch::PlaneStrain), frictionMatchName(FrictionMatch::Compression)};
  return {frictionMatchName(FrictionMatch::Compression), frictionMatchName(FrictionMatch::Extension),
          frictionMatchName(FrictionMatch::Inscribed)};
}
FrictionMatch defaultFrictionMatch(int dimension) {
  return dimension == 2 ? FrictionMatch::PlaneStrain : FrictionMatch::Compression;
}

const std::vector<std::string>& shapeNames() {
  static const std::vector<std::string> names = {"box", "sphere", "file"};
  return names;
}
const char* shapeName(Shape s) { return nameIn(shapeNames(), s); }

const std::vector<std::string>& heatIntegratorNames() {
  static const std::vector<std::string> names = {"backward_euler", "bdf2", "crank_nicolson"};
  return names;
}
const char* heatIntegratorName(HeatIntegrator i) { return nameIn(heatIntegratorNames(), i); }

const std::vector<std::string>& heatTransferNames() {
  static const std::vector<std::string> names = {"pic", "flip", "blend", "affine"};
  return names;
}
const char* heatTransferName(HeatTransfer t) { return nameIn(heatTransferNames(), t); }

const std::vector<std::string>& heatOperatorNames() {
  static const std::vector<std::string> names = {"auto", "assembled", "matrix_free"};
  return names;
}
const char* heatOperatorName(HeatOperator o) { return nameIn(heatOperatorNames(), o); }

const std::vector<std::string>& momentumIntegrationNames() {
  static const std::vector<std::string> names = {"explicit", "implicit"};
  return names;
}
const char* momentumIntegrationName(MomentumIntegration i) { return nameIn(momentumIntegrationNames(), i); }

const std::vector<std::string>& hessianFormNames() {
  static const std::vector<std::string> names = {"matrix_free", "assembled"};
  return names;
}
const char* hessianFormName(HessianForm h) { return nameIn(hessianFormNames(), h); }

const std::vector<std::string>& partitionerNames() {
  static const std::vector<std::string> names = {"sfc", "metis"};
  return names;
}
const char* partitionerName(Partitioner p) { return nameIn(partitionerNames(), p); }

const SceneSchema& sceneSchema() {
  static const SceneSchema schema = buildSchema();
  return schema;
}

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
  o << "  domain      " << fmt(s.lower) << " .. " << fmt(s.upper) << " m, dx " << fmt(s.dx) << " m\n";
  o << "  grid        " << per_axis << " = " << nodes << " nodes (at most), blocks of " << s.block_size
    << "^" << s.dimension << " nodes\n";
  o << "  kernel      " << choicesOf("kernel").at(static_cast<int>(s.kernel) - 1) << "\n";
  if (s.has(Effect::Mechanics))
    o << "  transfer    " << (s.flip_blend > 0 ? "APIC with a FLIP part, flip_blend " + fmt(s.flip_blend) : std::string("APIC"))
      << "\n";
  const bool mechanics = s.has(Effect::Mechanics);
  o << "  time        end " << fmt(s.end_time) << " s, " << s.frames << " frames (every "
    << fmt(s.end_time / s.frames) << " s), ";
  if (mechanics)
    o << "cfl " << fmt(s.cfl) << ", dt in [" << fmt(s.dt_min) << ", " << fmt(s.dt_max) << "] s\n";
  else  // heat alone steps at heat.dt, else dt_max
    o << "dt " << fmt(s.heat.dt > 0 ? s.heat.dt : s.dt_max) << " s\n";
  if (s.momentum_integrator == MomentumIntegration::Implicit)
    o << "  integrator  implicit (backward Euler, Newton on PETSc SNES, options -momentum_), hessian "
      << hessianFormName(s.hessian) << "; dt from the motion only\n";
  Names on, off;
  for (std::size_t i = 0; i < effectNames().size(); ++i)
    (s.has(static_cast<Effect>(i)) ? on : off).push_back(effectNames()[i]);
  o << "  effects on  " << (on.empty() ? "(none)" : yamlcheck::join(on)) << "\n";
  o << "  effects off " << (off.empty() ? "(none)" : yamlcheck::join(off)) << "\n";
  if (s.has(Effect::Gravity)) o << "  gravity     " << fmt(s.gravity) << " m/s^2\n";

  o << "materials (" << s.materials.size() << ")\n";
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const MaterialSpec& m = s.materials[i];
    o << "  [" << i << "] " << m.name << ": " << (m.model ? modelName(*m.model) : "no mechanical model")
      << (isSand(m.model) ? " (sand)" : "")
      << ", density " << fmt(m.density) << " kg/m^3\n";
    if (s.has(Effect::Mechanics))
      o << "      mu " << fmt(m.mu) << " Pa, lambda " << fmt(m.lambda) << " Pa\n";
    if (m.friction_angle_deg)
      o << "      friction angle " << fmt(*m.friction_angle_deg) << " deg, " << frictionMatchName(*m.friction_match)
        << " match\n";
    if (m.alpha) o << "      Drucker-Prager alpha " << fmt(*m.alpha) << "\n";
    if (m.mu_of_I)
      o << "      mu(I): mu_s " << fmt(m.mu_of_I->mu_s) << ", mu_2 " << fmt(m.mu_of_I->mu_2) << ", I_0 "
        << fmt(m.mu_of_I->I_0) << ", grain diameter " << fmt(m.mu_of_I->grain_diameter) << " m, grain density "
        << fmt(m.mu_of_I->grain_density) << " kg/m^3\n";
    if (m.volume_correction) o << "      volume correction: separated grains re-pack without stress\n";
    if (s.has(Effect::Heat))
      o << "      specific heat " << (m.tables.count("specific_heat") ? "by table" : fmt(m.specific_heat) + " J/(kg K)")
        << ", conductivity " << (m.tables.count("conductivity") ? "by table" : fmt(m.conductivity) + " W/(m K)") << "\n";
    if (m.expansion_coefficient)
      o << "      expansion " << fmt(*m.expansion_coefficient) << " 1/K from "
        << fmt(m.reference_temperature.value_or(0)) << " K\n";
    if (m.taylor_quinney) o << "      Taylor-Quinney " << fmt(*m.taylor_quinney) << "\n";
    if (m.melting_temperature)
      o << "      melts at " << fmt(*m.melting_temperature) << " K, latent heat "
        << fmt(m.latent_heat.value_or(0)) << " J/kg, melted mu x" << fmt(m.melted_mu_factor) << "\n";
    for (const auto& [q, t] : m.tables)
      o << "      table " << q << ": " << t.temperature.size() << " points over " << fmt(t.temperature.front())
        << " .. " << fmt(t.temperature.back()) << " K\n";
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
    o << ", velocity " << fmt(b.velocity) << " m/s";
    if (s.has(Effect::Heat)) o << ", temperature " << fmt(b.temperature) << " K";
    o << "\n";
  }

  o << "boundaries (" << s.boundary_cells << " cells)\n";
  const Names& types = choicesOf("boundaries.*.type");
  for (std::size_t i = 0; i < 2 * D; ++i) {
    const WallSpec& w = s.walls[i];
    std::string say;  // what the scene's effects read of the wall
    if (mechanics) say = types.at(static_cast<int>(w.type)) + (w.type != WallType::Sticky ? ", friction " + fmt(w.friction) : "");
    if (s.has(Effect::Heat))
      say += std::string(mechanics ? ", " : "") +
             (w.temperature ? "temperature " + fmt(*w.temperature) + " K"
              : w.heat_flux ? "heat flux " + fmt(*w.heat_flux) + " W/m^2"
                            : "insulated");
    o << "  " << kWallNames[i] << "  " << say << "\n";
  }

  if (s.has(Effect::Heat)) {
    const HeatSpec& h = s.heat;
    o << "heat\n  integrator " << heatIntegratorName(h.integrator) << ", kernel " << choicesOf("heat.kernel").at(static_cast<int>(h.kernel) - 1)
      << ", transfer " << heatTransferName(h.transfer);
    if (h.transfer == HeatTransfer::Blend || h.transfer == HeatTransfer::Affine) o << " (flip " << fmt(h.flip_blend) << ")";
    o << ", operator " << heatOperatorName(h.operator_type) << ", dt "
      << (h.dt > 0 ? fmt(h.dt) + " s" : "from time step control");
    if (h.every > 0) o << ", every " << h.every << " mechanics steps";
    o << "\n";
    for (const auto& src : h.sources)
      o << "  source " << fmt(src.lower) << " .. " << fmt(src.upper) << ": " << fmt(src.power_density) << " W/m^3\n";
    for (const auto& f : h.fixed)
      o << "  fixed " << fmt(f.lower) << " .. " << fmt(f.upper) << ": " << fmt(f.temperature) << " K\n";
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
