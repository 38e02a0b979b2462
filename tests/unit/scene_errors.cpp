// Malformed scenes: each must fail before any work with file:line, the key path and what is allowed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "scene/scene.hpp"

using namespace caldera;

namespace {

// A valid scene, one line per key, so each case below changes a known line.
const std::vector<std::string> kBase = {
    "dimension: 2",                                                                // 1
    "domain: {lower: [0, 0], upper: [1, 1], dx: 0.1}",                             // 2
    "time: {end: 1}",                                                              // 3
    "effects: [mechanics]",                                                        // 4
    "materials: [{name: m, model: fixed_corotated, density: 1, mu: 1, lambda: 1}]",  // 5
    "bodies: [{shape: box, lower: [0, 0], upper: [0.5, 0.5], material: m}]",       // 6
};

// kBase with lines replaced (1..6) or appended (7, 8, ...); "" deletes a line.
std::string edit(const std::map<int, std::string>& lines) {
  std::ostringstream out;
  for (int i = 1; i <= static_cast<int>(kBase.size()); ++i) {
    auto it = lines.find(i);
    const std::string& text = it == lines.end() ? kBase[i - 1] : it->second;
    if (!text.empty()) out << text << "\n";
  }
  for (const auto& [n, text] : lines)
    if (n > static_cast<int>(kBase.size())) out << text << "\n";
  return out.str();
}

const std::string kHeatMaterial =
    "materials: [{name: m, model: fixed_corotated, density: 1, mu: 1, lambda: 1, specific_heat: 1, "
    "conductivity: 1";
const std::string kHeatBody =
    "bodies: [{shape: box, lower: [0, 0], upper: [0.5, 0.5], material: m, temperature: 300}]";

struct Case {
  const char* what;
  std::string yaml;
  std::string where;               // "t.yaml:LINE: path"
  std::vector<std::string> also;   // further text the message must contain
};

std::vector<Case> cases() {
  return {
      {"implicit with the linear kernel", edit({{3, "time: {end: 1, integrator: implicit}"}, {7, "kernel: linear"}}),
       "t.yaml:3: time.integrator", {"implicit needs kernel quadratic or cubic"}},
      {"implicit misspelt", edit({{3, "time: {end: 1, integrator: implicitt}"}}), "t.yaml:3: time.integrator",
       {"allowed: explicit, implicit"}},
      {"hessian without the implicit integrator", edit({{3, "time: {end: 1, hessian: assembled}"}}),
       "t.yaml:3: time.hessian", {"implicit integrator only"}},
      {"unknown top-level key", edit({{7, "colour: red"}}), "t.yaml:7: colour: unknown key",
       {"allowed: dimension, domain, kernel"}},
      {"unknown nested key, typo", edit({{2, "domain: {lower: [0, 0], upper: [1, 1], dx: 0.1, blok_size: 4}"}}),
       "t.yaml:2: domain.blok_size: unknown key", {"did you mean 'block_size'", "allowed: lower, upper, dx"}},
      {"typo in a block map", edit({{5, "materials:\n  - name: m\n    model: fixed_corotated\n    densty: 1"}}),
       "t.yaml:8: materials[0].densty: unknown key", {"did you mean 'density'"}},
      {"wrong type", edit({{2, "domain: {lower: [0, 0], upper: [1, 1], dx: abc}"}}), "t.yaml:2: domain.dx",
       {"expected a number, got 'abc'"}},
      {"quoted number", edit({{2, "domain: {lower: [0, 0], upper: [1, 1], dx: \"0.1\"}"}}),
       "t.yaml:2: domain.dx", {"expected a number"}},
      {"negative dx", edit({{2, "domain: {lower: [0, 0], upper: [1, 1], dx: -0.1}"}}), "t.yaml:2: domain.dx",
       {"must be > 0, got -0.1"}},
      {"dx not dividing the domain", edit({{2, "domain: {lower: [0, 0], upper: [1, 1], dx: 0.3}"}}),
       "t.yaml:2: domain.dx", {"whole number of cells"}},
      {"dimension 4", edit({{1, "dimension: 4"}}), "t.yaml:1: dimension", {"'4' is not allowed", "allowed: 2, 3"}},
      {"vector of wrong length", edit({{2, "domain: {lower: [0, 0, 0], upper: [1, 1], dx: 0.1}"}}),
       "t.yaml:2: domain.lower", {"expected a list of 2 numbers", "got 3"}},
      {"lower >= upper", edit({{6, "bodies: [{shape: box, lower: [0.5, 0], upper: [0.5, 0.5], material: m}]"}}),
       "t.yaml:6: bodies[0].upper", {"must exceed lower", "along x"}},
      {"body outside the domain", edit({{6, "bodies: [{shape: box, lower: [0, 0], upper: [0.5, 1.5], material: m}]"}}),
       "t.yaml:6: bodies[0]", {"outside the domain", "along y"}},
      {"sphere outside the domain",
       edit({{6, "bodies: [{shape: sphere, center: [0.1, 0.5], radius: 0.2, material: m}]"}}),
       "t.yaml:6: bodies[0]", {"outside the domain", "along x"}},
      {"unknown material in a body",
       edit({{6, "bodies: [{shape: box, lower: [0, 0], upper: [0.5, 0.5], material: sand}]"}}),
       "t.yaml:6: bodies[0].material", {"'sand' is not allowed", "defined materials: m"}},
      {"key of another shape", edit({{6, "bodies: [{shape: box, center: [0, 0], material: m}]"}}),
       "t.yaml:6: bodies[0].center: unknown key", {"allowed: shape, material"}},
      {"duplicate material",
       edit({{5, "materials: [{name: m, model: neo_hookean, density: 1, mu: 1, lambda: 1},\n"
                 "            {name: m, model: neo_hookean, density: 2, mu: 1, lambda: 1}]"}}),
       "t.yaml:6: materials[1].name", {"'m' is already defined at line 5"}},
      {"unknown model", edit({{5, "materials: [{name: m, model: jelly, density: 1, mu: 1, lambda: 1}]"}}),
       "t.yaml:5: materials[0].model",
       {"allowed: fixed_corotated, neo_hookean, stvk_hencky, quartic, unilateral_quartic"}},
      {"mechanics without a model", edit({{5, "materials: [{name: m, density: 1, mu: 1, lambda: 1}]"}}),
       "t.yaml:5: materials[0].model: missing", {"one of fixed_corotated, neo_hookean"}},
      {"unknown effect", edit({{4, "effects: [mechanics, magnetism]"}}), "t.yaml:4: effects[1]",
       {"'magnetism' is not allowed",
        "allowed: mechanics, gravity, plasticity, heat, phase_change, thermal_expansion, plastic_heating"}},
      {"effect listed twice", edit({{4, "effects: [mechanics, mechanics]"}}), "t.yaml:4: effects[1]",
       {"listed twice"}},
      {"no effects", edit({{4, "effects: []"}}), "t.yaml:4: effects", {"at least 1 item"}},
      {"heat without conductivity",
       edit({{4, "effects: [mechanics, heat]"},
             {5, "materials: [{name: m, model: fixed_corotated, density: 1, mu: 1, lambda: 1, specific_heat: 1}]"},
             {6, kHeatBody}}),
       "t.yaml:5: materials[0].conductivity: missing for material 'm'",
       {"the heat effect needs specific_heat and conductivity"}},
      {"heat without a body temperature", edit({{4, "effects: [mechanics, heat]"}, {5, kHeatMaterial + "}]"}}),
       "t.yaml:6: bodies[0].temperature: missing", {"a number >= 0"}},
      {"plasticity without friction angle",
       edit({{4, "effects: [mechanics, plasticity]"},
             {5, "materials: [{name: m, model: unilateral_quartic, density: 1, mu: 1, lambda: 1}]"}}),
       "t.yaml:5: materials[0].friction_angle_deg: missing for material 'm'",
       {"the plasticity effect needs friction_angle_deg, or alpha"}},
      {"friction angle and alpha",
       edit({{5, "materials: [{name: m, model: quartic, density: 1, mu: 1, lambda: 1, friction_angle_deg: 30, alpha: 0.2}]"}}),
       "t.yaml:5: materials[0].alpha", {"not several"}},
      {"volume correction on an elastic model",
       edit({{5, "materials: [{name: m, model: neo_hookean, density: 1, mu: 1, lambda: 1, volume_correction: true}]"}}),
       "t.yaml:5: materials[0].volume_correction", {"is for the sand models"}},
      {"volume correction without plasticity",
       edit({{5, "materials: [{name: m, model: quartic, density: 1, mu: 1, lambda: 1, volume_correction: true}]"}}),
       "t.yaml:5: materials[0].volume_correction", {"plasticity effect is off"}},
      {"volume correction not a boolean",
       edit({{4, "effects: [mechanics, plasticity]"},
             {5, "materials: [{name: m, model: quartic, density: 1, mu: 1, lambda: 1, friction_angle_deg: 30, "
                 "volume_correction: 1.5}]"}}),
       "t.yaml:5: materials[0].volume_correction", {"true or false"}},
      {"friction angle 90",
       edit({{5, "materials: [{name: m, model: quartic, density: 1, mu: 1, lambda: 1, friction_angle_deg: 90}]"}}),
       "t.yaml:5: materials[0].friction_angle_deg", {"must be in [0, 90)"}},
      {"poisson ratio 0.5",
       edit({{5, "materials: [{name: m, model: neo_hookean, density: 1, youngs_modulus: 1, poisson_ratio: 0.5}]"}}),
       "t.yaml:5: materials[0].poisson_ratio", {"must be in [0, 0.5), got 0.5"}},
      {"E with mu",
       edit({{5, "materials: [{name: m, model: neo_hookean, density: 1, youngs_modulus: 1, poisson_ratio: 0.2, mu: 1}]"}}),
       "t.yaml:5: materials[0].mu", {"youngs_modulus and poisson_ratio, or mu and lambda, not several"}},
      {"E without poisson ratio",
       edit({{4, "effects: [heat]"}, {5, "materials: [{name: m, model: neo_hookean, density: 1, youngs_modulus: 1, "
                                         "specific_heat: 1, conductivity: 1}]"}, {6, kHeatBody}}),
       "t.yaml:5: materials[0].poisson_ratio: missing", {"come as a set"}},
      {"negative density", edit({{5, "materials: [{name: m, model: neo_hookean, density: -1, mu: 1, lambda: 1}]"}}),
       "t.yaml:5: materials[0].density", {"must be > 0"}},
      {"flip_blend above 1", edit({{7, "flip_blend: 1.5"}}), "t.yaml:7: flip_blend", {"must be in [0, 1], got 1.5"}},
      {"flip_blend without mechanics", edit({{4, "effects: [heat]"}, {5, kHeatMaterial + "}]"}, {6, kHeatBody}, {7, "flip_blend: 0.9"}}),
       "t.yaml:7: flip_blend", {"mechanics effect is off"}},
      {"cfl 0", edit({{3, "time: {end: 1, cfl: 0}"}}), "t.yaml:3: time.cfl", {"must be in (0, 1], got 0"}},
      {"frames 0", edit({{3, "time: {end: 1, frames: 0}"}}), "t.yaml:3: time.frames", {"must be >= 1, got 0"}},
      {"frames not whole", edit({{3, "time: {end: 1, frames: 2.5}"}}), "t.yaml:3: time.frames",
       {"expected a whole number"}},
      {"missing time", edit({{3, ""}}), "t.yaml:1: time.end: missing", {"a number > 0"}},
      {"dt_min above dt_max", edit({{3, "time: {end: 1, dt_max: 1e-4, dt_min: 1e-3}"}}), "t.yaml:3: time.dt_min",
       {"must not exceed dt_max"}},
      {"YAML syntax error", edit({{2, "domain: {lower: [0, 0], upper: [1, 1], dx: 0.1"}}), "t.yaml:3:",
       {"YAML syntax error"}},
      {"empty document", "", "t.yaml:1:", {"expected a map", "dimension, domain"}},
      {"duplicate key", edit({{7, "seed: 1"}, {8, "seed: 2"}}), "t.yaml:8: seed", {"given twice (first at line 7)"}},
      {"unknown wall type", edit({{7, "boundaries: {x_lower: {type: stiky}}"}}), "t.yaml:7: boundaries.x_lower.type",
       {"did you mean 'sticky'", "allowed: sticky, slip, separating"}},
      {"friction on a sticky wall", edit({{7, "boundaries: {y_lower: {type: sticky, friction: 0.5}}"}}),
       "t.yaml:7: boundaries.y_lower.friction", {"a sticky wall takes no friction"}},
      {"a default friction no wall takes",
       edit({{7, "boundaries: {default: {type: sticky, friction: 0.5}, x_lower: {type: slip, friction: 0}}"}}),
       "t.yaml:7: boundaries.default.friction", {"no wall takes this friction"}},
      {"z wall in 2D", edit({{7, "boundaries: {z_lower: {type: slip}}"}}), "t.yaml:7: boundaries.z_lower",
       {"only when dimension is 3"}},
      {"wall heat condition without heat", edit({{7, "boundaries: {x_lower: {temperature: 300}}"}}),
       "t.yaml:7: boundaries.x_lower.temperature", {"the heat effect is off"}},
      {"wall temperature and flux",
       edit({{4, "effects: [mechanics, heat]"}, {5, kHeatMaterial + "}]"}, {6, kHeatBody},
             {7, "boundaries: {x_lower: {temperature: 300, heat_flux: 1}}"}}),
       "t.yaml:7: boundaries.x_lower.heat_flux", {"not both"}},
      {"phase_change without latent heat",
       edit({{4, "effects: [mechanics, heat, phase_change]"}, {5, kHeatMaterial + ", melting_temperature: 273}]"},
             {6, kHeatBody}}),
       "t.yaml:5: materials[0].latent_heat: missing for material 'm'",
       {"the phase_change effect needs melting_temperature and latent_heat"}},
      {"thermal expansion without reference temperature",
       edit({{4, "effects: [mechanics, heat, thermal_expansion]"},
             {5, kHeatMaterial + ", expansion_coefficient: 1e-5}]"}, {6, kHeatBody}}),
       "t.yaml:5: materials[0].reference_temperature: missing", {"thermal_expansion"}},
      {"plastic heating without heat", edit({{4, "effects: [mechanics, plasticity, plastic_heating]"}}),
       "t.yaml:4: effects", {"plastic_heating needs the heat effect"}},
      {"phase change without heat", edit({{4, "effects: [mechanics, phase_change]"}}), "t.yaml:4: effects",
       {"phase_change needs the heat effect"}},
      {"sand model without mechanics",
       edit({{4, "effects: [heat]"},
             {5, "materials: [{name: m, model: quartic, density: 1, specific_heat: 1, conductivity: 1}]"},
             {6, kHeatBody}}),
       "t.yaml:5: materials[0].model", {"sand model", "needs the mechanics effect"}},
      {"unknown kernel", edit({{7, "kernel: quintic"}}), "t.yaml:7: kernel", {"allowed: linear, quadratic, cubic"}},
      {"gravity without the effect", edit({{7, "gravity: [0, -1]"}}), "t.yaml:7: gravity",
       {"the gravity effect is off"}},
      {"gravity of wrong length", edit({{4, "effects: [mechanics, gravity]"}, {7, "gravity: [0, -1, 0]"}}),
       "t.yaml:7: gravity", {"expected a list of 2 numbers"}},
      {"particles per cell not a square",
       edit({{6, "bodies: [{shape: box, lower: [0, 0], upper: [0.5, 0.5], material: m, particles_per_cell: 5}]"}}),
       "t.yaml:6: bodies[0].particles_per_cell", {"n^2"}},
      {"jitter not a flag",
       edit({{6, "bodies: [{shape: box, lower: [0, 0], upper: [0.5, 0.5], material: m, jitter: maybe}]"}}),
       "t.yaml:6: bodies[0].jitter", {"expected true or false"}},
      {"missing particle file", edit({{6, "bodies: [{shape: file, path: nowhere.csv, material: m}]"}}),
       "t.yaml:6: bodies[0].path", {"cannot read particle file", "nowhere.csv"}},
      {"table temperatures not increasing",
       edit({{5, "materials: [{name: m, model: neo_hookean, density: 1, mu: 1, lambda: 1,\n"
                 "  tables: {mu: {temperature: [300, 200], value: [1, 2]}}}]"}}),
       "t.yaml:6: materials[0].tables.mu.temperature[1]", {"increase strictly"}},
      {"unknown table", edit({{5, "materials: [{name: m, model: neo_hookean, density: 1, mu: 1, lambda: 1,\n"
                                  "  tables: {density: {temperature: [1, 2], value: [1, 2]}}}]"}}),
       "t.yaml:6: materials[0].tables.density: unknown key", {"allowed: mu, lambda"}},
      {"heat section without heat", edit({{7, "heat: {integrator: bdf2}"}}), "t.yaml:7: heat",
       {"the heat effect is off"}},
      {"unknown heat integrator",
       edit({{4, "effects: [mechanics, heat]"}, {5, kHeatMaterial + "}]"}, {6, kHeatBody},
             {7, "heat: {integrator: euler}"}}),
       "t.yaml:7: heat.integrator", {"allowed: backward_euler, bdf2, crank_nicolson"}},
      {"section not a map", edit({{7, "output: yes"}}), "t.yaml:7: output", {"expected a map"}},
      {"unknown partitioner", edit({{7, "parallel: {partitioner: random}"}}), "t.yaml:7: parallel.partitioner",
       {"allowed: sfc, metis"}},
  };
}

TEST(SceneErrors, EachMalformedSceneIsRejectedWithWhereAndWhat) {
  const auto all = cases();
  ASSERT_GE(all.size(), 20u);
  for (const Case& c : all) {
    SCOPED_TRACE(std::string(c.what) + "\n--- scene ---\n" + c.yaml);
    try {
      parseScene(c.yaml, "t.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(c.where, 0), 0u) << "message: " << msg << "\nexpected start: " << c.where;
      for (const auto& text : c.also) EXPECT_NE(msg.find(text), std::string::npos) << "message: " << msg << "\nmissing: " << text;
    }
  }
}

TEST(SceneErrors, TheBaseSceneIsValid) { EXPECT_NO_THROW(parseScene(edit({}), "t.yaml")); }

TEST(SceneErrors, MissingFileIsAnInputError) {
  EXPECT_THROW(loadScene("/nonexistent/scene.yaml"), InputError);
  EXPECT_THROW(loadScene(std::filesystem::temp_directory_path().string()), InputError);
}

TEST(SceneErrors, LoadSceneNamesThePathInMessages) {
  const auto path = std::filesystem::temp_directory_path() / "caldera_scene_errors_bad.yaml";
  std::ofstream(path) << edit({{3, "time: {end: -1}"}});
  try {
    loadScene(path.string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":3: time.end", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
