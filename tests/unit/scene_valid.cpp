// Valid scenes: defaults filled in, parameters resolved, 2D and 3D, and describe().
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "material/materials.hpp"
#include "scene/scene.hpp"

using namespace caldera;

namespace {

const char* kMinimal2D = R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 2], dx: 0.1}
time: {end: 1}
effects: [mechanics]
materials: [{name: jelly, model: neo_hookean, density: 1000, mu: 10, lambda: 20}]
bodies: [{shape: box, lower: [0.1, 0.1], upper: [0.5, 0.5], material: jelly}]
)";

TEST(SceneValid, MinimalSceneGetsEveryDefault) {
  const Scene s = parseScene(kMinimal2D, "min.yaml");
  EXPECT_EQ(s.file, "min.yaml");
  EXPECT_EQ(s.dimension, 2);
  EXPECT_EQ(s.lower, (Vector{0, 0}));
  EXPECT_EQ(s.upper, (Vector{1, 2}));
  EXPECT_DOUBLE_EQ(s.dx, 0.1);
  EXPECT_EQ(s.block_size, 4);
  EXPECT_EQ(s.kernel, KernelOrder::Quadratic);
  EXPECT_DOUBLE_EQ(s.end_time, 1);
  EXPECT_EQ(s.frames, 1);
  EXPECT_DOUBLE_EQ(s.cfl, 0.4);
  EXPECT_DOUBLE_EQ(s.dt_max, 1e-3);
  EXPECT_DOUBLE_EQ(s.dt_min, 1e-12);
  EXPECT_EQ(s.effects, std::set<Effect>{Effect::Mechanics});
  EXPECT_EQ(s.gravity, (Vector{0, 0})) << "no gravity effect, no gravity";
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(s.materials[0].mu, 10);
  EXPECT_DOUBLE_EQ(s.materials[0].lambda, 20);
  EXPECT_FALSE(s.materials[0].friction_angle_deg);
  EXPECT_FALSE(s.materials[0].alpha);
  EXPECT_FALSE(s.materials[0].latent_heat);
  EXPECT_DOUBLE_EQ(s.materials[0].melted_mu_factor, 1e-3);
  EXPECT_EQ(s.materials[0].line, 6);
  ASSERT_EQ(s.bodies.size(), 1u);
  const BodySpec& b = s.bodies[0];
  EXPECT_EQ(b.shape, Shape::Box);
  EXPECT_EQ(b.material_index, 0);
  EXPECT_EQ(b.particles_per_cell, 4);
  EXPECT_FALSE(b.jitter);
  EXPECT_EQ(b.velocity, (Vector{0, 0}));
  EXPECT_EQ(b.line, 7);
  for (const WallSpec& w : s.walls) {
    EXPECT_EQ(w.type, WallType::Separating);
    EXPECT_EQ(w.friction, 0);
    EXPECT_FALSE(w.temperature);
    EXPECT_FALSE(w.heat_flux);
  }
  EXPECT_EQ(s.boundary_cells, 3);  // the quadratic kernel's support
  EXPECT_EQ(s.heat.integrator, HeatIntegrator::BackwardEuler);
  EXPECT_EQ(s.heat.transfer, HeatTransfer::Affine);
  EXPECT_EQ(s.heat.kernel, KernelOrder::Linear);
  EXPECT_EQ(s.heat.operator_type, HeatOperator::Assembled);
  EXPECT_EQ(s.heat.every, 0);  // not given: the Simulation uses kDefaultHeatEvery
  EXPECT_EQ(s.output_directory, "output");
  EXPECT_TRUE(s.write_output);
  EXPECT_EQ(s.checkpoint_every_frames, 0);
  EXPECT_EQ(s.partitioner, Partitioner::Sfc);
  EXPECT_DOUBLE_EQ(s.rebalance_threshold, 1.1);
  EXPECT_EQ(s.seed, 1u);
}

TEST(SceneValid, YoungsModulusAndPoissonRatioBecomeLameParameters) {
  const double E = 3.5e5, nu = 0.3;
  const Scene s = parseScene(R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.25}
time: {end: 1}
effects: [mechanics]
materials: [{name: s, model: stvk_hencky, density: 1600, youngs_modulus: 3.5e5, poisson_ratio: 0.3}]
bodies: [{shape: sphere, center: [0.5, 0.5], radius: 0.25, material: s}]
)",
                             "e.yaml");
  EXPECT_EQ(s.materials[0].mu, E / (2 * (1 + nu)));
  EXPECT_EQ(s.materials[0].lambda, E * nu / ((1 + nu) * (1 - 2 * nu)));
}

TEST(SceneValid, GravityDefaultsDownYIn2DAnd3D) {
  std::string two = kMinimal2D;
  two.replace(two.find("[mechanics]"), 11, "[mechanics, gravity]");
  EXPECT_EQ(parseScene(two, "g2.yaml").gravity, (Vector{0, -9.81}));

  const Scene s = parseScene(R"(
dimension: 3
domain: {lower: [0, 0, 0], upper: [1, 1, 1], dx: 0.125, block_size: 8}
kernel: cubic
time: {end: 2, frames: 20, cfl: 0.5}
effects: [mechanics, gravity]
materials: [{name: a, model: fixed_corotated, density: 1, mu: 1, lambda: 1},
            {name: b, model: quartic, density: 2, mu: 2, lambda: 2, friction_angle_deg: 35}]
bodies:
  - {shape: box, lower: [0, 0, 0], upper: [1, 0.5, 1], material: b, particles_per_cell: 27, jitter: true}
  - {shape: sphere, center: [0.5, 0.75, 0.5], radius: 0.2, material: a, velocity: [0, -1, 0]}
boundaries:
  default: {type: slip, friction: 0.5}
  y_lower: {type: sticky}
  z_upper: {friction: 0.1}
  cells: 3
)",
                             "g3.yaml");
  EXPECT_EQ(s.dimension, 3);
  EXPECT_EQ(s.kernel, KernelOrder::Cubic);
  EXPECT_EQ(s.block_size, 8);
  EXPECT_EQ(s.frames, 20);
  EXPECT_EQ(s.gravity, (Vector{0, -9.81, 0}));
  ASSERT_EQ(s.bodies.size(), 2u);
  EXPECT_EQ(s.bodies[0].material_index, 1);
  EXPECT_EQ(s.bodies[0].particles_per_cell, 27);
  EXPECT_TRUE(s.bodies[0].jitter);
  EXPECT_EQ(s.bodies[1].material_index, 0);
  EXPECT_EQ(s.bodies[1].particles_per_cell, 8) << "default 2^D";
  EXPECT_EQ(s.bodies[1].velocity, (Vector{0, -1, 0}));
  EXPECT_EQ(s.materials[1].friction_angle_deg, 35.0);
  // Walls: x_lower, x_upper, y_lower, y_upper, z_lower, z_upper; each inherits `default`.
  EXPECT_EQ(s.walls[0].type, WallType::Slip);
  EXPECT_EQ(s.walls[0].friction, 0.5);
  EXPECT_EQ(s.walls[2].type, WallType::Sticky);
  EXPECT_EQ(s.walls[5].type, WallType::Slip);
  EXPECT_EQ(s.walls[5].friction, 0.1);
  EXPECT_EQ(s.boundary_cells, 3);
}

const char* kEverything = R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.05}
time: {end: 1, frames: 10}
effects: [mechanics, gravity, plasticity, heat, phase_change, thermal_expansion, plastic_heating]
materials:
  - name: sand
    model: unilateral_quartic
    density: 1600
    youngs_modulus: 1e5
    poisson_ratio: 0.25
    alpha: 0.2
    specific_heat: 800
    expansion_coefficient: 1e-5
    reference_temperature: 293
    taylor_quinney: 0.9
    melting_temperature: 1900
    latent_heat: 2e5
    tables: {conductivity: {temperature: [200, 400], value: [0.2, 0.4]}}
bodies: [{shape: box, lower: [0, 0], upper: [1, 0.5], material: sand, temperature: 300}]
boundaries:
  default: {heat_flux: 10}
  x_lower: {type: sticky, temperature: 400}
heat: {integrator: bdf2, transfer: blend, flip_blend: 0.9, operator: matrix_free, dt: 0.01,
       sources: [{lower: [0, 0], upper: [0.5, 0.5], power_density: 1e3}],
       fixed: [{lower: [0.5, 0], upper: [1, 0.1], temperature: 350}]}
output: {directory: out, write: false, checkpoint_every_frames: 5}
parallel: {partitioner: metis, rebalance_threshold: 1.2}
seed: 7
)";

TEST(SceneValid, EveryEffectAndSection) {
  const Scene s = parseScene(kEverything, "all.yaml");
  EXPECT_EQ(s.effects.size(), effectNames().size());
  const MaterialSpec& m = s.materials[0];
  EXPECT_EQ(m.alpha, 0.2);
  EXPECT_EQ(m.conductivity, 0.2) << "the table's first value stands in for the constant";
  ASSERT_EQ(m.tables.count("conductivity"), 1u);
  EXPECT_EQ(m.tables.at("conductivity").value, (std::vector<double>{0.2, 0.4}));
  EXPECT_EQ(m.taylor_quinney, 0.9);
  EXPECT_EQ(m.latent_heat, 2e5);
  EXPECT_EQ(s.bodies[0].temperature, 300);
  EXPECT_EQ(s.walls[0].temperature, 400.0);
  EXPECT_FALSE(s.walls[0].heat_flux) << "a wall's own heat condition replaces the default's";
  EXPECT_EQ(s.walls[1].heat_flux, 10.0);
  EXPECT_EQ(s.heat.integrator, HeatIntegrator::BDF2);
  EXPECT_EQ(s.heat.transfer, HeatTransfer::Blend);
  EXPECT_EQ(s.heat.flip_blend, 0.9);
  EXPECT_EQ(s.heat.operator_type, HeatOperator::MatrixFree);
  EXPECT_EQ(s.heat.dt, 0.01);
  ASSERT_EQ(s.heat.sources.size(), 1u);
  EXPECT_EQ(s.heat.sources[0].power_density, 1e3);
  ASSERT_EQ(s.heat.fixed.size(), 1u);
  EXPECT_EQ(s.heat.fixed[0].temperature, 350);
  EXPECT_EQ(s.output_directory, "out");
  EXPECT_FALSE(s.write_output);
  EXPECT_EQ(s.checkpoint_every_frames, 5);
  EXPECT_EQ(s.partitioner, Partitioner::Metis);
  EXPECT_EQ(s.seed, 7u);
}

TEST(SceneValid, TablesStandInForConstants) {
  const Scene s = parseScene(R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.5}
time: {end: 1}
effects: [mechanics]
materials:
  - {name: m, model: neo_hookean, density: 1,
     tables: {mu: {temperature: [1, 2], value: [5, 6]}, lambda: {temperature: [1, 2], value: [7, 8]}}}
bodies: [{shape: box, lower: [0, 0], upper: [1, 1], material: m}]
)",
                             "t.yaml");
  EXPECT_EQ(s.materials[0].mu, 5);
  EXPECT_EQ(s.materials[0].lambda, 7);
}

TEST(SceneValid, HeatOnlySceneNeedsNoElasticity) {
  const Scene s = parseScene(R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.1}
time: {end: 1}
effects: [heat]
materials: [{name: rod, model: fixed_corotated, density: 1, specific_heat: 2, conductivity: 3}]
bodies: [{shape: box, lower: [0, 0], upper: [1, 0.2], material: rod, temperature: 0}]
)",
                             "h.yaml");
  EXPECT_EQ(s.effects, std::set<Effect>{Effect::Heat});
  EXPECT_EQ(s.gravity, (Vector{0, 0}));
  EXPECT_EQ(s.materials[0].specific_heat, 2);
}

TEST(SceneValid, HeatOnlyMaterialNeedsNoModel) {
  const Scene s = parseScene(R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.1}
time: {end: 1}
effects: [heat]
materials: [{name: rod, density: 1, specific_heat: 2, conductivity: 3}]
bodies: [{shape: box, lower: [0, 0], upper: [1, 0.2], material: rod, temperature: 0}]
)",
                             "h.yaml");
  EXPECT_FALSE(s.materials[0].model);
  EXPECT_NE(describe(s).find("rod: no mechanical model"), std::string::npos) << describe(s);
  const std::vector<Material> m = resolveMaterials(s);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_FALSE(m[0].yield);
  EXPECT_EQ(m[0].spec->conductivity, 3);
}

TEST(SceneValid, ParticleFilePathIsRelativeToTheSceneFile) {
  const auto dir = std::filesystem::temp_directory_path() / "caldera_scene_valid";
  std::filesystem::create_directories(dir / "data");
  std::ofstream(dir / "data" / "p.csv") << "x,y\n0.5,0.5\n";
  std::ofstream(dir / "scene.yaml") << R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.1}
time: {end: 1}
effects: [mechanics]
materials: [{name: m, model: neo_hookean, density: 1, mu: 1, lambda: 1}]
bodies: [{shape: file, path: data/p.csv, material: m}]
)";
  const Scene s = loadScene((dir / "scene.yaml").string());
  EXPECT_EQ(s.bodies[0].path, (dir / "data" / "p.csv").string());
  std::filesystem::remove_all(dir);
}

TEST(SceneDescribe, NamesEveryEffectOnAndOff) {
  const std::string all = describe(parseScene(kEverything, "all.yaml"));
  const auto on = all.find("effects on"), off = all.find("effects off");
  ASSERT_NE(on, std::string::npos) << all;
  ASSERT_NE(off, std::string::npos) << all;
  const std::string on_line = all.substr(on, all.find('\n', on) - on);
  for (const auto& name : effectNames()) EXPECT_NE(on_line.find(name), std::string::npos) << name << "\n" << all;
  EXPECT_NE(all.find("effects off (none)"), std::string::npos) << all;

  const std::string min = describe(parseScene(kMinimal2D, "min.yaml"));
  const auto line = [&](const char* label) {
    const auto at = min.find(label);
    return min.substr(at, min.find('\n', at) - at);
  };
  EXPECT_EQ(line("effects on"), "effects on  mechanics");
  EXPECT_EQ(line("effects off"), "effects off gravity, plasticity, heat, phase_change, thermal_expansion, plastic_heating");
}

TEST(SceneDescribe, ShowsResolvedParameters) {
  const std::string d = describe(parseScene(kEverything, "all.yaml"));
  for (const char* text : {"scene all.yaml", "21 x 21 = 441 nodes", "kernel      quadratic", "10 frames",
                           "sand: unilateral_quartic (sand)", "mu 40000 Pa, lambda 40000 Pa", "alpha 0.2",
                           "conductivity by table", "table conductivity", "x_lower  sticky, temperature 400 K",
                           "x_upper  separating, friction 0, heat flux 10 W/m^2", "integrator bdf2",
                           "transfer blend (flip 0.9)", "source", "fixed", "writes nothing", "every 5 frames",
                           "partitioner metis", "seed 7"})
    EXPECT_NE(d.find(text), std::string::npos) << "missing: " << text << "\n" << d;
}

}  // namespace

// describe() says what the scene's effects read: heat alone has no cfl, wall types, friction or
// gravity, and its step is heat's.
TEST(SceneValid, DescribeOfHeatAloneShowsNoMechanicsSettings) {
  const Scene s = parseScene(R"(
dimension: 2
domain: {lower: [0, 0], upper: [1, 0.5], dx: 0.02}
time: {end: 1.0, dt_max: 0.05}
effects: [heat]
materials: [{name: rock, density: 2000, specific_heat: 800, conductivity: 400}]
bodies: [{shape: box, lower: [0.2, 0.1], upper: [0.6, 0.3], material: rock, temperature: 600}]
boundaries: {y_lower: {temperature: 300}}
)", "heat.yaml");
  const std::string d = describe(s);
  for (const char* word : {"cfl", "friction", "separating", "gravity  "}) EXPECT_EQ(d.find(word), std::string::npos) << word << "\n" << d;
  EXPECT_NE(d.find("dt 0.05 s"), std::string::npos) << d;
  EXPECT_NE(d.find("y_lower  temperature 300 K"), std::string::npos) << d;
}
