// Heat's own time step beside the mechanics (docs/heat.md, "Heat's own time step"): with
// heat.every = k heat solves once every k mechanics steps over all the time since its last solve,
// with heat.dt once its own step has passed, and run() makes it catch up at every frame end.
// Checked on a hot sand slide on an insulated floor with a 600 K / 300 K split body:
//   - the number of heat solves (k = 7: ceil(steps / 7); heat.dt: one per heat.dt);
//   - energy: sum m c theta is unchanged to 1e-10 relative (insulated: what the solves conserve);
//   - heat.operator = auto (which switches between the assembled and the shell operator while it
//     probes) gives the assembled run's temperatures to 1e-8 K, and names its choice;
//   - heat.every with heat.dt, or without mechanics, is refused as bad input.
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace caldera {
namespace {

std::string slide(const std::string& heat, const std::string& effects = "mechanics, gravity, plasticity, heat") {
  return "dimension: 2\n"
         "domain: {lower: [0, 0], upper: [0.6, 0.3], dx: 0.01}\n"
         "time: {end: 0.02, frames: 2, cfl: 0.4, dt_max: 2.0e-4}\n"
         "effects: [" + effects + "]\n"
         "materials:\n"
         "  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3,\n"
         "     friction_angle_deg: 30, specific_heat: 800, conductivity: 400}\n"
         "bodies:\n"
         "  - {shape: box, lower: [0.02, 0.02], upper: [0.10, 0.10], material: sand, particles_per_cell: 4,\n"
         "     velocity: [2, 0], temperature: 600}\n"
         "  - {shape: box, lower: [0.10, 0.02], upper: [0.18, 0.10], material: sand, particles_per_cell: 4,\n"
         "     velocity: [2, 0], temperature: 300}\n"
         "boundaries: {default: {type: separating, friction: 0.5}, y_lower: {type: sticky}}\n"
         "heat: {" + heat + "}\n"
         "output: {write: false}\n";
}

double thermal(const Simulation<2>& sim) { return sim.totals().thermal; }

std::vector<double> temperatures(Simulation<2>& sim) {
  const auto& P = sim.particles();
  std::vector<std::pair<double, double>> v;
  for (std::size_t p = 0; p < P.size(); ++p) v.push_back({static_cast<double>(P.integers(P.id)[p]), P.data(P.find("temperature"))[p]});
  std::sort(v.begin(), v.end());
  std::vector<double> t;
  for (auto& e : v) t.push_back(e.second);
  return t;
}

TEST(HeatOwnStep, EveryKStepsCountsAndConserves) {
  Simulation<2> sim(PETSC_COMM_WORLD, parseScene(slide("every: 7"), "every"));
  const double e0 = thermal(sim);
  const int steps = 50;
  for (int s = 0; s < steps; ++s) sim.step(sim.stableTimeStep());
  EXPECT_EQ(sim.heatSolves(), steps / 7);
  sim.step(sim.stableTimeStep(), true);  // a frame end: heat catches up
  EXPECT_EQ(sim.heatSolves(), steps / 7 + 1);
  const double e1 = thermal(sim);
  std::printf("every 7: %ld heat solves in %d steps, energy change %.3e relative\n", sim.heatSolves(), steps + 1,
              (e1 - e0) / e0);
  EXPECT_NEAR(e1, e0, 1e-10 * e0);
  // Heat did conduct: the hot and cold halves exchanged heat.
  const auto t = temperatures(sim);
  EXPECT_GT(std::count_if(t.begin(), t.end(), [](double x) { return x > 301 && x < 599; }), 10);
}

TEST(HeatOwnStep, OwnDtAndFrameEnds) {
  Simulation<2> sim(PETSC_COMM_WORLD, parseScene(slide("dt: 1.0e-3"), "own-dt"));
  const double e0 = thermal(sim);
  std::ostringstream out;
  ASSERT_TRUE(sim.run(out));
  // end 0.02 s with heat.dt = 1 ms: 20 solves (the frame ends fall on heat steps).
  EXPECT_EQ(sim.heatSolves(), 20);
  EXPECT_NE(out.str().find("heat solves 10"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("heat: 20 solves (heat.dt"), std::string::npos) << out.str();
  EXPECT_NEAR(thermal(sim), e0, 1e-10 * e0);
}

TEST(HeatOwnStep, AutoOperatorMatchesAssembled) {
  std::vector<std::vector<double>> t;
  for (const char* op : {"assembled", "auto", "matrix_free"}) {
    Simulation<2> sim(PETSC_COMM_WORLD, parseScene(slide(std::string("every: 2, operator: ") + op), op));
    for (int s = 0; s < 40; ++s) sim.step(sim.stableTimeStep());
    t.push_back(temperatures(sim));
    const std::string summary = sim.summary();
    std::printf("%s: %s", op, summary.substr(summary.find("heat:")).c_str());
    if (std::string(op) == "auto") EXPECT_NE(summary.find("operator auto: "), std::string::npos) << summary;
    if (std::string(op) == "auto") EXPECT_NE(summary.find("per solve from running measurements (last measured: assembled"), std::string::npos) << summary;
    // Every solve is counted under the operator it used: all of them for a fixed heat.operator.
    long assembled = -1, shell = -1;
    const std::size_t at = summary.find("; solves: ");
    ASSERT_NE(at, std::string::npos) << summary;
    ASSERT_EQ(std::sscanf(summary.c_str() + at, "; solves: %ld assembled, %ld matrix_free", &assembled, &shell), 2);
    EXPECT_EQ(assembled + shell, sim.heatSolves()) << summary;
    if (std::string(op) == "assembled") EXPECT_EQ(shell, 0) << summary;
    if (std::string(op) == "matrix_free") EXPECT_EQ(assembled, 0) << summary;
    if (std::string(op) == "auto") EXPECT_GE(assembled, 1) << summary;  // the first moving rebuild probes it
    if (std::string(op) == "auto") EXPECT_GE(shell, 1) << summary;      // and the second the shell
  }
  double worst = 0;
  for (std::size_t k = 1; k < t.size(); ++k)
    for (std::size_t p = 0; p < t[0].size(); ++p) worst = std::max(worst, std::abs(t[k][p] - t[0][p]));
  std::printf("auto / matrix_free vs assembled: max |dT| %.3e K\n", worst);
  EXPECT_LT(worst, 1e-8);
}

TEST(HeatOwnStep, BadKeysAreRefused) {
  EXPECT_THROW(parseScene(slide("every: 3, dt: 1.0e-3"), "both"), InputError);
  EXPECT_THROW(parseScene(slide("every: 0"), "zero"), InputError);
  EXPECT_THROW(parseScene(slide("every: 3", "heat"), "heat-only"), InputError);
}

}  // namespace
}  // namespace caldera
