// docs/scene.md is the reference of the format: it must name every key and allowed value the parser
// knows, its tables' defaults must be what the parser fills in, its numeric ranges what the parser
// accepts and refuses, and its complete example must be a valid scene.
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
#include "sim/simulation.hpp"

using namespace caldera;

namespace {

std::string readDocs() {
  std::ifstream in(std::string(CALDERA_SOURCE_DIR) + "/docs/scene.md");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SceneDocs, NameEveryKeyAndAllowedValue) {
  const std::string docs = readDocs();
  ASSERT_FALSE(docs.empty());
  for (const auto& [section, keys] : sceneSchema().keys)
    for (const auto& key : keys)
      EXPECT_NE(docs.find("`" + key + "`"), std::string::npos) << "key " << key << " of '" << section << "'";
  for (const auto& [key, values] : sceneSchema().choices)
    for (const auto& value : values)
      EXPECT_NE(docs.find("`" + value + "`"), std::string::npos) << "value " << value << " of " << key;
}

// A documented key: its row's default and allowed columns (the allowed text is the "meaning"
// column where the table has no "allowed" one).
struct DocRow {
  std::string defaultText, allowed;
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

// rows[section][key]; section "" is the top level (the "## Top level" table).
std::map<std::string, std::map<std::string, DocRow>> docRows(const std::string& docs) {
  std::map<std::string, std::map<std::string, DocRow>> rows;
  std::stringstream in(docs);
  std::string line, section;
  int defaultCol = -1, allowedCol = -1;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      section = line.substr(3);
      if (section == "Top level") section = "";
      defaultCol = allowedCol = -1;
    } else if (line.rfind("### ", 0) == 0) {
      section = "(" + line.substr(4) + ")";  // sub-tables are not probed
    } else if (line.rfind("| ", 0) == 0 && line.rfind("| `", 0) != 0) {  // a table's header
      const auto head = cells(line);
      defaultCol = allowedCol = -1;
      for (int c = 0; c < static_cast<int>(head.size()); ++c) {
        if (head[c] == "default") defaultCol = c;
        if (head[c] == "allowed" || (head[c] == "meaning" && allowedCol < 0)) allowedCol = c;
      }
    } else if (line.rfind("| `", 0) == 0 && defaultCol >= 0) {
      const auto row = cells(line);
      if (static_cast<int>(row.size()) <= std::max(defaultCol, allowedCol)) continue;
      if (row[0].find('`', 1) != row[0].size() - 1) continue;  // "`lower`, `upper`": several keys
      const std::string key = row[0].substr(1, row[0].size() - 2);
      rows[section][key] = {row.at(defaultCol), allowedCol >= 0 ? row.at(allowedCol) : ""};
    }
  }
  return rows;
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

// Equal as numbers when both are ("1e-3" and "0.001"), else as text.
bool sameValue(const std::string& a, const std::string& b) {
  char* ea = nullptr;
  char* eb = nullptr;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  if (!a.empty() && !b.empty() && *ea == 0 && *eb == 0) return x == y;
  return a == b;
}

// What the parser fills in for a key the scene does not give, as docs/scene.md writes it.
using Value = std::function<std::string(const Scene&)>;
std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
std::string name(const std::string& choice, int index) { return sceneSchema().choices.at(choice).at(index); }

const std::map<std::pair<std::string, std::string>, Value>& defaults() {
  static const std::map<std::pair<std::string, std::string>, Value> d = {
      {{"", "kernel"}, [](const Scene& s) { return "`" + name("kernel", static_cast<int>(s.kernel) - 1) + "`"; }},
      {{"", "flip_blend"}, [](const Scene& s) { return num(s.flip_blend); }},
      {{"", "seed"}, [](const Scene& s) { return num(s.seed); }},
      {{"domain", "block_size"}, [](const Scene& s) { return num(s.block_size); }},
      {{"time", "frames"}, [](const Scene& s) { return num(s.frames); }},
      {{"time", "cfl"}, [](const Scene& s) { return num(s.cfl); }},
      {{"time", "dt_max"}, [](const Scene& s) { return num(s.dt_max); }},
      {{"time", "dt_min"}, [](const Scene& s) { return num(s.dt_min); }},
      {{"time", "integrator"}, [](const Scene& s) { return "`" + std::string(momentumIntegrationName(s.momentum_integrator)) + "`"; }},
      {{"time", "hessian"}, [](const Scene& s) { return "`" + std::string(hessianFormName(s.hessian)) + "`"; }},
      {{"materials", "volume_correction"}, [](const Scene& s) { return s.materials[0].volume_correction ? "`true`" : "`false`"; }},
      {{"materials", "melted_mu_factor"}, [](const Scene& s) { return num(s.materials[0].melted_mu_factor); }},
      {{"heat", "integrator"}, [](const Scene& s) { return "`" + std::string(heatIntegratorName(s.heat.integrator)) + "`"; }},
      {{"heat", "kernel"}, [](const Scene& s) { return "`" + name("kernel", static_cast<int>(s.heat.kernel) - 1) + "`"; }},
      {{"heat", "transfer"}, [](const Scene& s) { return "`" + std::string(heatTransferName(s.heat.transfer)) + "`"; }},
      {{"heat", "flip_blend"}, [](const Scene& s) { return num(s.heat.flip_blend); }},
      {{"heat", "operator"}, [](const Scene& s) { return "`" + std::string(heatOperatorName(s.heat.operator_type)) + "`"; }},
      {{"heat", "dt"}, [](const Scene& s) { return num(s.heat.dt); }},
      // 0 = not given: the Simulation then solves heat every kDefaultHeatEvery steps.
      {{"heat", "every"}, [](const Scene& s) { return num(s.heat.every > 0 ? s.heat.every : Simulation<2>::kDefaultHeatEvery); }},
      {{"output", "directory"}, [](const Scene& s) { return "`" + s.output_directory + "`"; }},
      {{"output", "checkpoint_every_frames"}, [](const Scene& s) { return num(s.checkpoint_every_frames); }},
      {{"parallel", "partitioner"}, [](const Scene& s) { return "`" + std::string(partitionerName(s.partitioner)) + "`"; }},
      {{"parallel", "rebalance_threshold"}, [](const Scene& s) { return num(s.rebalance_threshold); }},
  };
  return d;
}

TEST(SceneDocs, DefaultsAreTheParsers) {
  const auto rows = docRows(readDocs());
  const Scene s = parseScene(probeScene({}), "probe.yaml");
  for (const auto& [where, value] : defaults()) {
    const auto& [section, key] = where;
    ASSERT_TRUE(rows.count(section) && rows.at(section).count(key)) << "no row for " << section << "." << key;
    EXPECT_PRED2(sameValue, rows.at(section).at(key).defaultText, value(s)) << section << "." << key;
  }
  EXPECT_EQ(rows.at("output").at("write").defaultText, "true");  // the probe writes nothing; the default:
  EXPECT_TRUE(parseScene("dimension: 2\ndomain: {lower: [0, 0], upper: [1, 1], dx: 0.1}\ntime: {end: 1}\n"
                         "effects: [mechanics]\nmaterials: [{name: m, model: fixed_corotated, density: 1, mu: 1, "
                         "lambda: 1}]\nbodies: [{shape: box, lower: [0.3, 0.3], upper: [0.6, 0.6], material: m}]\n",
                         "default.yaml").write_output);
}

// A documented numeric range at the start of the allowed text ("> 0", "≥ 1", "in [0, 0.5)"): the
// parser takes its bounds where they are closed and refuses them where open, and refuses a value
// just outside. Keys whose range holds only together with another key are left out.
TEST(SceneDocs, RangesAreTheParsers) {
  const auto rows = docRows(readDocs());
  const std::set<std::string> together = {"mu", "lambda", "youngs_modulus", "mu_s", "mu_2", "I_0", "grain_diameter",
                                          "grain_density", "alpha"};
  const std::regex bound(R"(^(>|≥) (-?[0-9.e+-]+)\b)"), interval(R"(^in ([\[(])(-?[0-9.e+-]+), (-?[0-9.e+-]+)([\])]))");
  int probed = 0;
  for (const std::string section : {"", "domain", "time", "materials", "heat", "output", "parallel"}) {
    if (!rows.count(section)) continue;
    for (const auto& [key, row] : rows.at(section)) {
      if (together.count(key)) continue;
      const bool integer = key == "frames" || key == "every" || key == "checkpoint_every_frames";
      const double eps = integer ? 1 : 1e-6;
      std::vector<std::pair<double, bool>> cases;  // value, accepted
      std::smatch m;
      if (std::regex_search(row.allowed, m, bound)) {
        const double lo = std::stod(m[2]);
        cases = {{lo, m[1] == "≥"}, {lo - eps, false}, {lo + (integer ? 1 : 1e-4), true}};
      } else if (std::regex_search(row.allowed, m, interval)) {
        const double lo = std::stod(m[2]), hi = std::stod(m[3]);
        cases = {{lo, m[1] == "["}, {hi, m[4] == "]"}, {lo - eps, false}, {hi + eps, false}, {0.5 * (lo + hi), true}};
      } else {
        continue;
      }
      ++probed;
      for (const auto& [v, accepted] : cases) {
        std::ostringstream text;
        text.precision(17);
        text << v;
        const std::string what = (section.empty() ? "" : section + ".") + key + ": " + text.str() + " (docs: " +
                                 row.allowed.substr(0, 40) + ")";
        if (accepted) EXPECT_NO_THROW(parseWith(section, key, text.str())) << what << " refused";
        else EXPECT_THROW(parseWith(section, key, text.str()), InputError) << what << " accepted";
      }
    }
  }
  EXPECT_GE(probed, 15) << "the ranges of docs/scene.md were not found";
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
