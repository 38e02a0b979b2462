// docs/scene.md is the reference of the format: it must have a row for every key of the schema
// (scene/schema.hpp) with the schema's type, unit, default, range and allowed values; the schema's
// defaults must be what the parser fills in and its ranges what the parser accepts and refuses;
// and the page's complete example must be a valid scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "scene/scene.hpp"
#include "scene/schema.hpp"
#include "sim/simulation.hpp"

using namespace caldera;

namespace {

std::string readDocs() {
  std::ifstream in(std::string(CALDERA_SOURCE_DIR) + "/docs/scene.md");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One documented key: the cells of its row (empty where the table has no such column).
struct DocRow {
  std::string type, unit, defaultText, allowed, shapes;
  int line = 0;
};

std::string trim(std::string t) {
  const auto b = t.find_first_not_of(' '), e = t.find_last_not_of(' ');
  return b == std::string::npos ? "" : t.substr(b, e - b + 1);
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line.substr(1));
  std::string c;
  while (std::getline(in, c, '|')) out.push_back(trim(c));
  return out;
}

// The `names` of a cell that holds only them: "`lower`, `upper`" gives both; else none.
std::vector<std::string> quotedNames(const std::string& cell) {
  static const std::regex list(R"(^`[^`]+`(, `[^`]+`)*$)"), name(R"(`([^`]+)`)");
  std::vector<std::string> out;
  if (!std::regex_match(cell, list)) return out;
  for (std::sregex_iterator it(cell.begin(), cell.end(), name), end; it != end; ++it) out.push_back((*it)[1]);
  return out;
}

// rows[path]: every row of docs/scene.md's key tables, by the schema's key path. A key table's
// header starts with "key" (top level) or "`section` key" (`time`, `materials[]`, ...).
std::map<std::string, DocRow> docRows(const std::string& docs) {
  std::map<std::string, DocRow> rows;
  std::stringstream in(docs);
  std::string line, section;
  bool inTable = false;
  std::map<std::string, int> col;
  static const std::regex header(R"(^(`([^`]+)` )?key$)");
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind("|", 0) != 0) {
      inTable = false;
      continue;
    }
    const auto c = cells(line);
    std::smatch m;
    if (!inTable) {  // a table's first line is its header
      inTable = !c.empty() && std::regex_match(c[0], m, header);
      if (!inTable) continue;
      section = m[2];
      col.clear();
      for (int i = 1; i < static_cast<int>(c.size()); ++i) col[c[i]] = i;
      continue;
    }
    if (line.rfind("|-", 0) == 0) continue;
    const auto at = [&](const char* name) { return col.count(name) && col[name] < static_cast<int>(c.size()) ? c[col[name]] : ""; };
    const auto keys = quotedNames(c.at(0));
    EXPECT_FALSE(keys.empty()) << "docs/scene.md:" << n << ": the key cell '" << c.at(0) << "' is not `key`, `key`, ...";
    for (const auto& key : keys)
      rows[section.empty() ? key : section + "." + key] = {at("type"), at("unit"), at("default"), at("allowed"), at("shapes"), n};
  }
  return rows;
}

// The docs' typography as the schema writes it: no markdown emphasis or code, ASCII operators
// and powers, single spaces.
std::string plain(const std::string& text) {
  std::string t = text;
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"`", ""}, {"*", ""}, {"≥", ">="}, {"≤", "<="}, {"²", "^2"}, {"³", "^3"}, {"−", "-"}}) {
    for (std::size_t at = t.find(from); at != std::string::npos; at = t.find(from, at)) {
      t.replace(at, from.size(), to);
      at += to.size();
    }
  }
  std::string out;
  for (char ch : t)
    if (ch != ' ' || (!out.empty() && out.back() != ' ')) out += ch;
  return trim(out);
}

// Equal as numbers when both are ("1e-3" and "0.001"), else as text.
bool sameValue(const std::string& a, const std::string& b) {
  char* ea = nullptr;
  char* eb = nullptr;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  if (!a.empty() && !b.empty() && *ea == 0 && *eb == 0) return x == y;
  return a == b;
}

// The default column as the schema says it.
std::string schemaDefault(const schema::Key& k) {
  switch (k.def) {
    case schema::Default::Required: return "required";
    case schema::Default::None: return "";
    default: return k.text;
  }
}

// Every key of the schema has its row in docs/scene.md, with the same type, unit, default, range
// (the allowed column starts with it: "> 0", ">= 1: ...", "in [0, 0.5)"), allowed names and
// shapes; and every row is a key of the schema.
TEST(SceneDocs, EveryKeyIsDocumentedAsInTheSchema) {
  const std::string docs = readDocs();
  ASSERT_FALSE(docs.empty());
  const auto rows = docRows(docs);
  for (const schema::Key& k : schema::keys()) {
    const auto it = rows.find(k.path);
    if (it == rows.end()) {
      ADD_FAILURE() << k.path << ": docs/scene.md has no row for this key (a table headed `" << k.path.substr(0, k.path.rfind('.'))
                    << "` key)";
      continue;
    }
    const DocRow& r = it->second;
    const std::string where = "docs/scene.md:" + std::to_string(r.line) + ": " + k.path + ": ";
    EXPECT_EQ(plain(r.type), schema::typeName(k.type)) << where << "the type differs from the schema's";
    EXPECT_EQ(plain(r.unit), k.unit) << where << "the unit differs from the schema's";
    EXPECT_PRED2(sameValue, plain(r.defaultText), schemaDefault(k)) << where << "the default differs from the schema's";
    const std::string allowed = plain(r.allowed);
    if (k.range) {
      const std::string range = k.range->text();
      const bool starts = allowed.compare(0, range.size(), range) == 0 &&
                          (allowed.size() == range.size() || std::string(" ,;:(").find(allowed[range.size()]) != std::string::npos);
      EXPECT_TRUE(starts) << where << "the allowed column '" << r.allowed << "' does not start with the schema's range '"
                          << range << "'";
    }
    for (const auto& name : k.choices)
      EXPECT_NE(r.allowed.find("`" + name + "`"), std::string::npos) << where << "the allowed value `" << name
                                                                       << "` is not named";
    if (k.path.rfind("bodies[].", 0) == 0) {
      const auto shapes = quotedNames(r.shapes);
      EXPECT_TRUE(k.shapes.empty() ? r.shapes == "all" : shapes == k.shapes)
          << where << "the shapes '" << r.shapes << "' differ from the schema's";
    }
  }
  for (const auto& [path, row] : rows) {
    bool known = false;
    for (const schema::Key& k : schema::keys()) known |= k.path == path;
    EXPECT_TRUE(known) << "docs/scene.md:" << row.line << ": " << path << " is no key of the schema";
  }
}

// A scene every probed key can be added to: mechanics and heat on, one material, one body; a
// probed key goes into its section's flow map (materials: the material's), replacing the base's.
using Section = std::map<std::string, std::string>;
std::string probeScene(const std::map<std::string, Section>& extra) {
  const auto add = [&](const std::string& section, Section keys) {
    if (extra.count(section))
      for (const auto& [k, v] : extra.at(section)) keys[k] = v;
    std::string out;
    for (const auto& [k, v] : keys) out += (out.empty() ? "" : ", ") + k + ": " + v;
    return "{" + out + "}";
  };
  std::ostringstream os;
  os << "dimension: 2\n";
  if (extra.count(""))
    for (const auto& [k, v] : extra.at("")) os << k << ": " << v << "\n";
  os << "domain: " << add("domain", {{"lower", "[0, 0]"}, {"upper", "[1, 1]"}, {"dx", "0.1"}}) << "\n"
     << "time: " << add("time", {{"end", "1"}}) << "\n"
     << "effects: [mechanics, heat]\n"
     << "materials:\n  - "
     << add("materials", {{"name", "m"}, {"model", "fixed_corotated"}, {"density", "1000"}, {"youngs_modulus", "1.0e6"},
                          {"poisson_ratio", "0.3"}, {"specific_heat", "800"}, {"conductivity", "1"}})
     << "\nbodies:\n  - {shape: box, lower: [0.3, 0.3], upper: [0.6, 0.6], material: m, temperature: 300}\n"
     << "heat: " << add("heat", {}) << "\noutput: " << add("output", {{"write", "false"}}) << "\nparallel: "
     << add("parallel", {}) << "\n";
  return os.str();
}

// Keys that come as a set (docs/scene.md): a probed one gets its partner with a valid value.
const std::map<std::string, std::pair<std::string, std::string>> kPartners = {
    {"melting_temperature", {"latent_heat", "1.0e5"}},
    {"latent_heat", {"melting_temperature", "1000"}},
    {"reference_temperature", {"expansion_coefficient", "1.0e-5"}},
    {"expansion_coefficient", {"reference_temperature", "300"}},
};

Scene parseWith(const std::string& section, const std::string& key, const std::string& value) {
  Section keys = {{key, value}};
  if (kPartners.count(key)) keys.insert(kPartners.at(key));
  return parseScene(probeScene({{section, keys}}), "probe.yaml");
}

// What the parser fills in for a key the scene does not give, as the schema writes it.
using Value = std::function<std::string(const Scene&)>;
std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

const std::map<std::string, Value>& defaults() {
  static const std::map<std::string, Value> d = {
      {"kernel", [](const Scene& s) { return std::string(kernelName(s.kernel)); }},
      {"flip_blend", [](const Scene& s) { return num(s.flip_blend); }},
      {"seed", [](const Scene& s) { return num(s.seed); }},
      {"domain.block_size", [](const Scene& s) { return num(s.block_size); }},
      {"time.frames", [](const Scene& s) { return num(s.frames); }},
      {"time.cfl", [](const Scene& s) { return num(s.cfl); }},
      {"time.dt_max", [](const Scene& s) { return num(s.dt_max); }},
      {"time.dt_min", [](const Scene& s) { return num(s.dt_min); }},
      {"time.integrator", [](const Scene& s) { return std::string(momentumIntegrationName(s.momentum_integrator)); }},
      {"time.hessian", [](const Scene& s) { return std::string(hessianFormName(s.hessian)); }},
      {"materials[].volume_correction", [](const Scene& s) { return s.materials[0].volume_correction ? "true" : "false"; }},
      {"materials[].melted_mu_factor", [](const Scene& s) { return num(s.materials[0].melted_mu_factor); }},
      {"materials[].friction_law", [](const Scene& s) { return std::string(s.materials[0].mu_of_I ? "mu_of_I" : "constant"); }},
      {"bodies[].jitter", [](const Scene& s) { return s.bodies[0].jitter ? "true" : "false"; }},
      {"boundaries.<wall>.type", [](const Scene& s) { return std::string(wallTypeName(s.walls[0].type)); }},
      {"boundaries.<wall>.friction", [](const Scene& s) { return num(s.walls[0].friction); }},
      {"heat.integrator", [](const Scene& s) { return std::string(heatIntegratorName(s.heat.integrator)); }},
      {"heat.kernel", [](const Scene& s) { return std::string(kernelName(s.heat.kernel)); }},
      {"heat.transfer", [](const Scene& s) { return std::string(heatTransferName(s.heat.transfer)); }},
      {"heat.flip_blend", [](const Scene& s) { return num(s.heat.flip_blend); }},
      {"heat.operator", [](const Scene& s) { return std::string(heatOperatorName(s.heat.operator_type)); }},
      {"heat.dt", [](const Scene& s) { return num(s.heat.dt); }},
      // 0 = not given: the Simulation then solves heat every kDefaultHeatEvery steps.
      {"heat.every", [](const Scene& s) { return num(s.heat.every > 0 ? s.heat.every : Simulation<2>::kDefaultHeatEvery); }},
      {"output.directory", [](const Scene& s) { return s.output_directory; }},
      {"output.checkpoint_every_frames", [](const Scene& s) { return num(s.checkpoint_every_frames); }},
      {"parallel.partitioner", [](const Scene& s) { return std::string(partitionerName(s.partitioner)); }},
      {"parallel.rebalance_threshold", [](const Scene& s) { return num(s.rebalance_threshold); }},
  };
  return d;
}

// The parser fills in the schema's defaults, and every default given as a value is probed here.
TEST(SceneDocs, DefaultsAreTheParsers) {
  const Scene s = parseScene(probeScene({}), "probe.yaml");
  for (const auto& [path, value] : defaults()) {
    const schema::Key& k = schema::row(path);
    EXPECT_EQ(k.def, schema::Default::Value) << path;
    EXPECT_PRED2(sameValue, k.text, value(s)) << path;
  }
  for (const schema::Key& k : schema::keys()) {
    if (k.def == schema::Default::Value && k.path != "output.write") {
      EXPECT_TRUE(defaults().count(k.path)) << k.path << ": a default the test does not probe";
    }
  }
  EXPECT_EQ(schema::row("output.write").text, "true");  // the probe writes nothing; the default:
  EXPECT_TRUE(parseScene("dimension: 2\ndomain: {lower: [0, 0], upper: [1, 1], dx: 0.1}\ntime: {end: 1}\n"
                         "effects: [mechanics]\nmaterials: [{name: m, model: fixed_corotated, density: 1, mu: 1, "
                         "lambda: 1}]\nbodies: [{shape: box, lower: [0.3, 0.3], upper: [0.6, 0.6], material: m}]\n",
                         "default.yaml").write_output);
}

// The schema's numeric ranges of the keys the probe scene can take (top level, domain, time,
// materials[], heat, output, parallel): the parser takes their bounds where they are closed and
// refuses them where open, and refuses a value just outside. Keys whose range holds only together
// with another key are left out.
TEST(SceneDocs, RangesAreTheParsers) {
  const std::set<std::string> together = {"mu", "lambda", "youngs_modulus", "mu_s", "mu_2", "I_0", "grain_diameter",
                                          "grain_density", "alpha", "block_size"};
  const std::set<std::string> sections = {"", "domain", "time", "materials", "heat", "output", "parallel"};
  int probed = 0;
  for (const schema::Key& k : schema::keys()) {
    const auto dot = k.path.find('.');
    std::string section = dot == std::string::npos ? "" : k.path.substr(0, dot);
    const std::string key = k.path.substr(dot == std::string::npos ? 0 : dot + 1);
    if (section == "materials[]") section = "materials";
    if (!k.range || !sections.count(section) || key.find('.') != std::string::npos || together.count(key)) continue;
    if (k.type != schema::Type::Number && k.type != schema::Type::Integer) continue;
    const yamlcheck::Range& r = *k.range;
    const bool integer = k.type == schema::Type::Integer;
    const double eps = integer ? 1 : 1e-6;
    std::vector<std::pair<double, bool>> cases;  // value, accepted
    if (std::isfinite(r.lo)) {
      cases.emplace_back(r.lo, !r.lo_open);
      cases.emplace_back(r.lo - eps, false);
    }
    if (std::isfinite(r.hi)) {
      cases.emplace_back(r.hi, !r.hi_open);
      cases.emplace_back(r.hi + eps, false);
    }
    if (cases.empty()) continue;
    const double inside = std::isfinite(r.hi) ? 0.5 * (r.lo + r.hi) : r.lo + (integer ? 1 : 1e-4);
    cases.push_back({integer ? std::ceil(inside) : inside, true});
    ++probed;
    for (const auto& [v, accepted] : cases) {
      std::ostringstream text;
      text.precision(17);
      text << v;
      const std::string what = k.path + ": " + text.str() + " (schema: " + r.text() + ")";
      if (accepted) {
        EXPECT_NO_THROW(parseWith(section, key, text.str())) << what << " refused";
      } else {
        EXPECT_THROW(parseWith(section, key, text.str()), InputError) << what << " accepted";
      }
    }
  }
  EXPECT_GE(probed, 20) << "the schema's ranges were not found";
}

TEST(SceneDocs, CompleteExampleIsValid) {
  const std::string docs = readDocs();
  const auto heading = docs.find("## A complete example");
  ASSERT_NE(heading, std::string::npos);
  const auto begin = docs.find("```yaml\n", heading) + 8;
  const auto end = docs.find("```", begin);
  const Scene s = parseScene(docs.substr(begin, end - begin), "docs/scene.md");
  EXPECT_EQ(s.effects.size(), effectNames().size());
  EXPECT_EQ(s.bodies.size(), 2u);
  EXPECT_EQ(s.bodies[1].material_index, 1);
}

}  // namespace
