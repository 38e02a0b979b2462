// The table of scene keys (schema.hpp explains the notation and where the defaults come from).
#include "scene/schema.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "scene/scene.hpp"

namespace caldera::schema {

using yamlcheck::anyNumber;
using yamlcheck::atLeast;
using yamlcheck::interval;
using yamlcheck::positive;

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// A row's default column.
struct Def {
  Default kind;
  double value = 0;
  std::string text;
};
Def required() { return {Default::Required, 0, ""}; }
Def none() { return {Default::None, 0, ""}; }
Def words(const std::string& rule) { return {Default::InWords, 0, rule}; }
Def value(double v) { return {Default::Value, v, fmt(v)}; }
Def value(int v) { return {Default::Value, static_cast<double>(v), std::to_string(v)}; }
Def value(bool v) { return {Default::Value, v ? 1.0 : 0.0, v ? "true" : "false"}; }
Def value(const char* name) { return {Default::Value, 0, name}; }
Def value(const std::string& name) { return {Default::Value, 0, name}; }

Key row(const std::string& path, Type type, const std::string& unit, const Def& d) {
  Key k;
  k.path = path;
  k.type = type;
  k.unit = unit;
  k.def = d.kind;
  k.value = d.value;
  k.text = d.text;
  return k;
}
Key number(const std::string& path, const std::string& unit, const Def& d, const Range& r) {
  Key k = row(path, Type::Number, unit, d);
  k.range = r;
  return k;
}
Key integer(const std::string& path, const Def& d, const Range& r) {  // counts: no unit
  Key k = row(path, Type::Integer, "", d);
  k.range = r;
  return k;
}
Key flag(const std::string& path, const Def& d) { return row(path, Type::Flag, "", d); }
Key text(const std::string& path, const Def& d) { return row(path, Type::Text, "", d); }
Key choice(const std::string& path, const Def& d, const Names& names) {
  Key k = row(path, Type::Choice, "", d);
  k.choices = names;
  return k;
}
Key vector(const std::string& path, const std::string& unit, const Def& d) { return row(path, Type::Vector, unit, d); }
Key numbers(const std::string& path, const std::string& unit, const Def& d, std::optional<Range> r, std::size_t min) {
  Key k = row(path, Type::Numbers, unit, d);
  k.range = r;
  k.min_items = min;
  return k;
}
Key choices(const std::string& path, const Def& d, const Names& names, std::size_t min) {
  Key k = row(path, Type::Choices, "", d);
  k.choices = names;
  k.min_items = min;
  return k;
}
Key map(const std::string& path, const Def& d) { return row(path, Type::Map, "", d); }
Key maps(const std::string& path, const Def& d, std::size_t min) {
  Key k = row(path, Type::Maps, "", d);
  k.min_items = min;
  return k;
}
Key only(Key k, const Names& shapes) {  // a body key of these shapes
  k.shapes = shapes;
  return k;
}

const Names kTableParameters = {"mu", "lambda", "friction_angle_deg", "conductivity", "specific_heat"};

std::string supportByKernel() {
  std::string s = "the kernel's support:";
  for (std::size_t i = 0; i < kernelNames().size(); ++i)
    s += std::string(i ? "," : "") + " " + std::to_string(kernelSupport(static_cast<KernelOrder>(i + 1))) + " (" +
         kernelNames()[i] + ")";
  return s;
}

// One row per key. The function names the type (number, integer, flag, text, choice, vector, and
// the lists numbers, choices, maps); value(s.x) quotes the initialiser of a Scene member, value("x")
// is a default the Scene has no member for, words() a rule the reader computes, none() not set.
std::vector<Key> buildTable() {
  const Scene s;  // the defaults: each initialiser once, in scene.hpp
  const HeatSpec& h = s.heat;
  const MaterialSpec m;
  const BodySpec b;
  const WallSpec w;
  const std::string wall = std::string(wallTypeName(w.type)) + ", friction " + fmt(w.friction) + ", insulated";
  const Range any = anyNumber(), fraction = interval(0, 1, false, false);
  std::vector<Key> t = {
      // key                                   unit        default                                 allowed
      choice("dimension",                                  required(),                             {"2", "3"}),
      map("domain",                                        required()),
      choice("kernel",                                     value(kernelName(s.kernel)),            kernelNames()),
      number("flip_blend",                     "",         value(s.flip_blend),                    fraction),
      map("time",                                          required()),
      vector("gravity",                        "m/s^2",    words("(0, -" + fmt(kStandardGravity) + "[, 0])")),
      choices("effects",                                   required(),                             effectNames(), 1),
      maps("materials",                                    required(),                             1),
      maps("bodies",                                       required(),                             1),
      map("boundaries",                                    words("all walls " + wall)),
      map("heat",                                          none()),
      map("output",                                        none()),
      map("parallel",                                      none()),
      integer("seed",                                      value(static_cast<int>(s.seed)),        atLeast(0)),

      vector("domain.lower",                   "m",        required()),
      vector("domain.upper",                   "m",        required()),
      number("domain.dx",                      "m",        required(),                             positive()),
      integer("domain.block_size",                         value(s.block_size),                    interval(1, 64, false, false)),

      number("time.end",                       "s",        required(),                             positive()),
      integer("time.frames",                               value(s.frames),                        atLeast(1)),
      number("time.cfl",                       "",         value(s.cfl),                           interval(0, 1, true, false)),
      number("time.dt_max",                    "s",        value(s.dt_max),                        positive()),
      number("time.dt_min",                    "s",        value(s.dt_min),                        positive()),
      choice("time.integrator",                            value(momentumIntegrationName(s.momentum_integrator)), momentumIntegrationNames()),
      choice("time.hessian",                               value(hessianFormName(s.hessian)),      hessianFormNames()),

      text("materials[].name",                             required()),
      choice("materials[].model",                          words("required with mechanics"),       modelNames()),
      number("materials[].density",            "kg/m^3",   required(),                             positive()),
      number("materials[].youngs_modulus",     "Pa",       none(),                                 positive()),
      number("materials[].poisson_ratio",      "",         none(),                                 interval(0, 0.5, false, true)),
      number("materials[].mu",                 "Pa",       none(),                                 positive()),
      number("materials[].lambda",             "Pa",       none(),                                 atLeast(0)),
      number("materials[].friction_angle_deg", "deg",      none(),                                 interval(0, 90, false, true)),
      choice("materials[].friction_match",                 words(std::string(frictionMatchName(defaultFrictionMatch(2))) +
                                                                 " (2D), " + frictionMatchName(defaultFrictionMatch(3)) + " (3D)"),
                                                                                                   frictionMatchNames()),
      number("materials[].alpha",              "",         none(),                                 atLeast(0)),
      choice("materials[].friction_law",                   value(frictionLawName(FrictionLaw::Constant)), frictionLawNames()),
      number("materials[].mu_s",               "",         none(),                                 atLeast(0)),
      number("materials[].mu_2",               "",         none(),                                 atLeast(0)),
      number("materials[].I_0",                "",         none(),                                 positive()),
      number("materials[].grain_diameter",     "m",        none(),                                 positive()),
      number("materials[].grain_density",      "kg/m^3",   none(),                                 positive()),
      flag("materials[].volume_correction",                value(m.volume_correction)),
      number("materials[].specific_heat",      "J/(kg K)", none(),                                 positive()),
      number("materials[].conductivity",       "W/(m K)",  none(),                                 positive()),
      number("materials[].expansion_coefficient", "1/K",   none(),                                 any),
      number("materials[].reference_temperature", "K",     none(),                                 positive()),
      number("materials[].taylor_quinney",     "",         none(),                                 fraction),
      number("materials[].melting_temperature", "K",       none(),                                 positive()),
      number("materials[].latent_heat",        "J/kg",     none(),                                 positive()),
      number("materials[].melted_mu_factor",   "",         value(m.melted_mu_factor),              interval(0, 1, true, false)),
      map("materials[].tables",                            none()),
  };
  for (const auto& q : kTableParameters) t.push_back(map("materials[].tables." + q, none()));
  const std::vector<Key> rest = {
      numbers("materials[].tables.<parameter>.temperature", "K", required(),                       positive(), 2),
      numbers("materials[].tables.<parameter>.value", "the parameter's", required(),                std::nullopt, 2),

      // Body keys in the order of their shapes' key lists (messages list them so).
      choice("bodies[].shape",                             required(),                             shapeNames()),
      text("bodies[].material",                            required()),
      vector("bodies[].velocity",              "m/s",      words("zero")),
      number("bodies[].temperature",           "K",        words("required with heat (unless a particle file has the "
                                                                 "column), else " + fmt(b.temperature)), atLeast(0)),
      integer("bodies[].particles_per_cell",               words("2^dimension"),                   atLeast(1)),
      only(vector("bodies[].lower",            "m",        required()),                            {"box"}),
      only(vector("bodies[].upper",            "m",        required()),                            {"box"}),
      only(vector("bodies[].center",           "m",        required()),                            {"sphere"}),
      only(number("bodies[].radius",           "m",        required(),                             positive()), {"sphere"}),
      only(flag("bodies[].jitter",                         value(b.jitter)),                       {"box", "sphere"}),
      only(text("bodies[].path",                           required()),                            {"file"}),

      map("boundaries.default",                            words(wall)),
  };
  t.insert(t.end(), rest.begin(), rest.end());
  for (const auto& face : wallNames()) t.push_back(map("boundaries." + face, words("as default")));
  const std::vector<Key> last = {
      integer("boundaries.cells",                          words(supportByKernel()),               interval(1, 64, false, false)),
      choice("boundaries.<wall>.type",                     value(wallTypeName(w.type)),            wallTypeNames()),
      number("boundaries.<wall>.friction",     "",         value(w.friction),                      atLeast(0)),
      number("boundaries.<wall>.temperature",  "K",        none(),                                 positive()),
      number("boundaries.<wall>.heat_flux",    "W/m^2",    none(),                                 any),

      choice("heat.integrator",                            value(heatIntegratorName(h.integrator)), heatIntegratorNames()),
      choice("heat.kernel",                                value(kernelName(h.kernel)),            kernelNames()),
      choice("heat.transfer",                              value(heatTransferName(h.transfer)),    heatTransferNames()),
      number("heat.flip_blend",                "",         value(h.flip_blend),                    fraction),
      choice("heat.operator",                              value(heatOperatorName(h.operator_type)), heatOperatorNames()),
      number("heat.dt",                        "s",        value(h.dt),                            atLeast(0)),
      integer("heat.every",                                value(kDefaultHeatEvery),         atLeast(1)),
      maps("heat.sources",                                 words("none"),                          0),
      maps("heat.fixed",                                   words("none"),                          0),
      vector("heat.sources[].lower",           "m",        required()),
      vector("heat.sources[].upper",           "m",        required()),
      number("heat.sources[].power_density",   "W/m^3",    required(),                             any),
      vector("heat.fixed[].lower",             "m",        required()),
      vector("heat.fixed[].upper",             "m",        required()),
      number("heat.fixed[].temperature",       "K",        required(),                             positive()),

      text("output.directory",                             value(s.output_directory)),
      flag("output.write",                                 value(s.write_output)),
      integer("output.checkpoint_every_frames",            value(s.checkpoint_every_frames),       atLeast(0)),

      choice("parallel.partitioner",                       value(partitionerName(s.partitioner)),  partitionerNames()),
      number("parallel.rebalance_threshold",   "",         value(s.rebalance_threshold),           atLeast(1)),
  };
  t.insert(t.end(), last.begin(), last.end());
  return t;
}

std::vector<std::string> segments(const std::string& path) {
  std::vector<std::string> out;
  std::stringstream in(path);
  std::string s;
  while (std::getline(in, s, '.')) out.push_back(s);
  return out;
}

// A row's segment against a field's: "materials[]" takes "materials[3]", "<wall>" any key.
bool matches(const std::string& pattern, const std::string& seg) {
  if (pattern.size() > 1 && pattern.front() == '<' && pattern.back() == '>') return true;
  if (pattern.size() > 2 && pattern.compare(pattern.size() - 2, 2, "[]") == 0) {
    const std::string name = pattern.substr(0, pattern.size() - 2);
    if (seg.compare(0, name.size() + 1, name + "[") != 0 || seg.back() != ']') return false;
    return seg.find_first_not_of("0123456789", name.size() + 1) == seg.size() - 1;
  }
  return pattern == seg;
}

std::string parent(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(0, dot);
}

[[noreturn]] void wrongType(const Key& k, const char* read) {
  throw std::logic_error("scene schema: " + k.path + " is a " + typeName(k.type) + ", read as " + read);
}

const Key& typed(const Field& f, Type type, const char* read) {
  const Key& k = rowOf(f.path());
  if (k.type != type) wrongType(k, read);
  return k;
}

Range rangeOf(const Key& k) { return k.range.value_or(anyNumber()); }

}  // namespace

const char* typeName(Type t) {
  switch (t) {
    case Type::Number: return "number";
    case Type::Integer: return "integer";
    case Type::Flag: return "true/false";
    case Type::Text: return "text";
    case Type::Choice: return "choice";
    case Type::Vector: return "vector";
    case Type::Numbers: return "list of numbers";
    case Type::Choices: return "list of choices";
    case Type::Map: return "map";
    case Type::Maps: return "list of maps";
  }
  return "?";
}

const std::vector<Key>& keys() {
  static const std::vector<Key> table = buildTable();
  return table;
}

const Key& row(const std::string& path) {
  for (const Key& k : keys())
    if (k.path == path) return k;
  throw std::logic_error("scene schema: no key " + path);
}

const Key& rowOf(const std::string& fieldPath) {
  const auto field = segments(fieldPath);
  for (const Key& k : keys()) {  // an exact row (boundaries.default) before a pattern's
    if (k.path == fieldPath) return k;
  }
  for (const Key& k : keys()) {
    const auto pattern = segments(k.path);
    if (pattern.size() != field.size()) continue;
    bool all = true;
    for (std::size_t i = 0; i < field.size() && all; ++i) all = matches(pattern[i], field[i]);
    if (all) return k;
  }
  throw std::logic_error("scene schema: no key for " + fieldPath);
}

const std::string& unit(const std::string& path) { return row(path).unit; }

Names keysOf(const std::string& section, const std::string& shape) {
  Names out;
  for (const Key& k : keys()) {
    if (parent(k.path) != section) continue;
    const bool taken = shape.empty() || k.shapes.empty() ||
                       std::find(k.shapes.begin(), k.shapes.end(), shape) != k.shapes.end();
    if (taken) out.push_back(k.path.substr(section.empty() ? 0 : section.size() + 1));
  }
  return out;
}

Names requiredKeys(const std::string& section) {
  Names out;
  for (const auto& key : keysOf(section))
    if (row(section.empty() ? key : section + "." + key).def == Default::Required) out.push_back(key);
  return out;
}

double number(const Field& f) {
  const Key& k = typed(f, Type::Number, "a number");
  if (k.def == Default::Required) return f.number(rangeOf(k));
  if (k.def != Default::Value) throw std::logic_error("scene schema: " + k.path + " has no default value");
  return f.number(k.value, rangeOf(k));
}

double numberOr(const Field& f, double fallback) {
  return f.number(fallback, rangeOf(typed(f, Type::Number, "a number")));
}

double requiredNumber(const Field& f) { return f.number(rangeOf(typed(f, Type::Number, "a number"))); }

std::optional<double> maybeNumber(const Field& f) {
  return f.maybeNumber(rangeOf(typed(f, Type::Number, "a number")));
}

int integer(const Field& f) {
  const Key& k = typed(f, Type::Integer, "an integer");
  if (k.def == Default::Required) return f.integer(rangeOf(k));
  if (k.def != Default::Value) throw std::logic_error("scene schema: " + k.path + " has no default value");
  return f.integer(static_cast<int>(k.value), rangeOf(k));
}

int integerOr(const Field& f, int fallback) {
  return f.integer(fallback, rangeOf(typed(f, Type::Integer, "an integer")));
}

bool flag(const Field& f) {
  const Key& k = typed(f, Type::Flag, "a flag");
  if (k.def != Default::Value) throw std::logic_error("scene schema: " + k.path + " has no default value");
  return f.flag(k.value != 0);
}

std::string text(const Field& f) {
  const Key& k = typed(f, Type::Text, "a text");
  return k.def == Default::Value ? f.text(k.text) : f.text();
}

std::string choice(const Field& f) {
  const Key& k = typed(f, Type::Choice, "a choice");
  if (k.def == Default::Required) return f.choice(k.choices);
  if (k.def != Default::Value) throw std::logic_error("scene schema: " + k.path + " has no default value");
  return f.choice(k.text, k.choices);
}

std::string choiceOr(const Field& f, const std::string& fallback) {
  return f.choice(fallback, typed(f, Type::Choice, "a choice").choices);
}

std::string requiredChoice(const Field& f) { return f.choice(typed(f, Type::Choice, "a choice").choices); }

std::vector<double> vector(const Field& f, std::size_t n) {
  return f.vector(n, rangeOf(typed(f, Type::Vector, "a vector")));
}

std::vector<double> numbers(const Field& f) {
  const Key& k = typed(f, Type::Numbers, "a list of numbers");
  return f.numbers(k.min_items, rangeOf(k));
}

std::vector<double> numbers(const Field& f, const Range& r) {
  return f.numbers(typed(f, Type::Numbers, "a list of numbers").min_items, r);
}

std::vector<Field> items(const Field& f) {
  const Key& k = rowOf(f.path());
  if (k.type != Type::Maps && k.type != Type::Choices) wrongType(k, "a list");
  return f.items(k.min_items);
}

}  // namespace caldera::schema
