// One entry of a scene's `materials`: its parameters read by their schema rows, checked as sets
// against the effects the scene enables, the friction law and the temperature tables.
#include "scene/material_reader.hpp"

#include <algorithm>
#include <functional>
#include <map>

#include "scene/number_text.hpp"
#include "scene/schema.hpp"

namespace caldera {

using yamlcheck::Field;
using yamlcheck::Names;

namespace {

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

template <class E>
E parsed(const Names& names, const std::string& v) {  // names in enum order
  return static_cast<E>(std::find(names.begin(), names.end(), v) - names.begin());
}

class MaterialReader {
 public:
  explicit MaterialReader(const Scene& scene) : s_(scene) {}

  Table readTable(const Field& t, const std::string& quantity) const {
    t.keys(schema::keysOf("materials[].tables.<parameter>"));
    Table table{schema::numbers(t["temperature"]),
                schema::numbers(t["value"], *schema::row("materials[]." + quantity).range)};
    if (table.value.size() != table.temperature.size())
      t["value"].fail("has " + std::to_string(table.value.size()) + " entries but temperature has " +
                      std::to_string(table.temperature.size()));
    for (std::size_t i = 1; i < table.temperature.size(); ++i)
      if (!(table.temperature[i] > table.temperature[i - 1]))
        t["temperature"].items()[i].fail("temperatures must increase strictly");
    return table;
  }

  MaterialSpec read(const Field& f) const {
    f.keys(schema::keysOf("materials[]"));
    MaterialSpec m;
    m.line = f.line();
    m.name = schema::text(f["name"]);
    const Field model = f["model"];  // a heat-only scene has no use for a mechanical model
    if (s_.has(Effect::Mechanics) || model.present())
      m.model = parsed<Model>(modelNames(), schema::requiredChoice(model));
    if (isSand(m.model) && !s_.has(Effect::Mechanics))
      model.fail(std::string("'") + modelName(*m.model) + "' is a sand model (" + henckyModelNames(", ") +
                 ") and needs the mechanics effect");
    m.density = schema::number(f["density"]);
    std::map<std::string, std::optional<double>> v;  // the optional numeric parameters
    for (const auto& key : schema::keysOf("materials[]")) {
      const schema::Key& k = schema::row("materials[]." + key);
      if (k.type == schema::Type::Number && k.def == schema::Default::None) v[key] = schema::maybeNumber(f[key]);
    }
    m.melted_mu_factor = schema::number(f["melted_mu_factor"]);

    const Field tables = f["tables"];
    const Names parameters = schema::keysOf("materials[].tables");
    tables.keys(parameters);
    for (const auto& q : parameters)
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
    const bool rate = schema::choice(law) == frictionLawName(FrictionLaw::MuOfI);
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
    m.volume_correction = schema::flag(vc);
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

 private:
  void requireEffect(const Field& f, Effect e) const { caldera::requireEffect(f, s_, e); }

  const Scene& s_;
};

}  // namespace

void requireEffect(const Field& f, const Scene& scene, Effect e) {
  if (f.present() && !scene.has(e))
    f.fail(std::string("given but the ") + effectName(e) + " effect is off; add " + effectName(e) +
           " to effects or remove this key");
}

MaterialSpec readMaterial(const Field& f, const Scene& scene) { return MaterialReader(scene).read(f); }

}  // namespace caldera
