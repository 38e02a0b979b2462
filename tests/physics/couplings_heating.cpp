// Plastic heating (spec section 3): the elastic energy the return mapping removes,
// dQ_p = chi V0_p (psi(h_trial) - psi(h)), is added to the particle as heat. A fast sand slide on a
// sticky floor, insulated, with a negligible conductivity (1e-9 W/(m K): the heat solve leaves the
// temperatures alone), so every joule of heat on the particles must come from plastic heating.
// Checked three ways to round-off: sum m c (theta - theta0) == Simulation::plasticHeat() ==
// chi sum V0 (psi_trial - psi_projected) recomputed here from F_trial = (I + dt C) F_old.
#include "material/return_mapping.hpp"
#include "material/materials.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <mpi.h>
#include <petscsys.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <unordered_map>

namespace caldera {
namespace {

constexpr double kT0 = 300, kChi = 0.9, kC = 800;

std::string slide(const std::string& effects) {
  std::ostringstream os;
  os << "dimension: 2\n"
     << "domain: {lower: [0, 0], upper: [0.6, 0.2], dx: 0.01}\n"
     << "time: {end: 1.0, cfl: 0.4, dt_max: 1.0e-3}\n"
     << "effects: [" << effects << "]\n"
     << "materials:\n"
     << "  - {name: sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3,\n"
     << "     friction_angle_deg: 30, specific_heat: " << kC << ", conductivity: 1.0e-9, taylor_quinney: " << kChi
     << "}\n"
     << "bodies:\n"
     << "  - {shape: box, lower: [0.02, 0.02], upper: [0.18, 0.10], material: sand, particles_per_cell: 4,\n"
     << "     velocity: [4, 0], temperature: " << kT0 << "}\n"
     << "boundaries: {default: {type: separating, friction: 0.5}, y_lower: {type: sticky}}\n"
     << "output: {write: false}\n";
  return os.str();
}

struct Result {
  double heatOnParticles = 0, plasticHeat = 0, recomputed = 0, maxRise = 0, maxDrop = 0;
  long projected = 0, steps = 0;
};

Result run(const std::string& effects, double end) {
  const Scene scene = parseScene(slide(effects), "slide.yaml");
  Simulation<2> sim(PETSC_COMM_WORLD, scene);
  const std::vector<Material> materials = resolveMaterials(scene);
  auto& P = sim.particles();
  const FieldId Ff = P.find("F"), Cf = P.find("C"), Tf = P.find("temperature");
  Result r;
  while (sim.time() < end) {
    // F before the step, by particle id (the step reorders particles).
    std::unordered_map<long, Mat<2>> Fold;
    for (std::size_t p = 0; p < P.size(); ++p)
      Fold[P.integers(P.id)[p]] = P.as<Mat<2>>(Ff)[p];
    const double dt = sim.stableTimeStep();
    sim.step(dt);
    ++r.steps;
    r.projected += sim.plasticity().projected + sim.plasticity().tip;
    const Mat<2>* C = P.as<Mat<2>>(Cf);
    const Mat<2>* F = P.as<Mat<2>>(Ff);
    for (std::size_t p = 0; p < P.size(); ++p) {
      const Material& m = materials[static_cast<int>(P.integers(P.material)[p])];
      Mat<2> Ftrial = (Mat<2>::Identity() + dt * C[p]) * Fold.at(P.integers(P.id)[p]);
      const PlasticUpdate<2> u = projectDeformation<2>(m.elasticity, *m.yield, Ftrial);
      EXPECT_LT((Ftrial - F[p]).norm(), 1e-12) << "the recomputed projection differs";
      r.recomputed += kChi * P.data(P.volume0)[p] * (u.psi_trial - u.psi_projected);
    }
  }
  const double* theta = P.data(Tf);
  for (std::size_t p = 0; p < P.size(); ++p) {
    r.heatOnParticles += P.data(P.mass)[p] * kC * (theta[p] - kT0);
    r.maxRise = std::max(r.maxRise, theta[p] - kT0);
    r.maxDrop = std::max(r.maxDrop, kT0 - theta[p]);
  }
  r.plasticHeat = sim.plasticHeat();
  return r;
}

}  // namespace

TEST(CouplingsHeating, PlasticHeatBalancesTheEnergyRemoved) {
  const Result r = run("mechanics, gravity, plasticity, heat, plastic_heating", 0.06);
  std::printf("plastic heating: %ld steps, %ld projections, sum m c dtheta = %.12e J, plasticHeat() = %.12e J, "
              "chi sum V0 dpsi = %.12e J, rel. differences %.2e / %.2e, max rise %.4g K, max drop %.3g K\n",
              r.steps, r.projected, r.heatOnParticles, r.plasticHeat, r.recomputed,
              std::abs(r.heatOnParticles - r.plasticHeat) / r.plasticHeat,
              std::abs(r.recomputed - r.plasticHeat) / r.plasticHeat, r.maxRise, r.maxDrop);
  ASSERT_GT(r.projected, 1000);        // the slide does yield
  ASSERT_GT(r.plasticHeat, 1e-6);      // and heats measurably
  EXPECT_GT(r.maxRise, 1e-4);
  EXPECT_NEAR(r.heatOnParticles, r.plasticHeat, 1e-9 * r.plasticHeat);
  EXPECT_NEAR(r.recomputed, r.plasticHeat, 1e-9 * r.plasticHeat);
  EXPECT_LT(r.maxDrop, 1e-9);  // dissipation never cools a particle
}

TEST(CouplingsHeating, NoHeatingWithoutTheEffect) {
  const Result r = run("mechanics, gravity, plasticity, heat", 0.03);
  std::printf("no plastic heating: %ld projections, max |theta - theta0| = %.3g K, plasticHeat() = %g\n",
              r.projected, std::max(r.maxRise, r.maxDrop), r.plasticHeat);
  ASSERT_GT(r.projected, 500);
  EXPECT_EQ(r.plasticHeat, 0.0);
  EXPECT_LT(std::max(r.maxRise, r.maxDrop), 1e-9);
  EXPECT_GT(r.recomputed, 0.0);  // there was plastic work to turn into heat
}

}  // namespace caldera
