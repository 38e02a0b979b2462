// Numerical cohesion under the implicit integrator. A sand block (Drucker–Prager, φ = 30° with the
// 2D plane-strain match, E = 10 MPa as configs/scenes/sand-column-2d.yaml, ν = 0.3, ρ = 1600;
// effects [mechanics, plasticity]; no gravity, separating walls far away) is two halves
// (0.1 × 0.1 m each) touching at x = 0.3 m that start moving apart at ∓1 m/s. Nothing physical holds
// them together: sand carries no tension (the return mapping makes a dilated state stress-free).
// But the implicit solve sees the elastic energy of F(v) before the return mapping: an energy that
// resists stretching couples the two halves' nodes within the step like a stiff spring, and at a
// step far above the explicit one that spring stops the separation before plasticity can release
// it. The unilateral quartic has no tensile energy, so the halves separate freely.
//
// Measured after t = 0.1 s (implicit: steps from the motion, cfl dx / max|v| = 4e-3 s, ~90x the
// explicit step cfl dx / (|v| + c) of StVK–Hencky, c = sqrt((2μ + λ)/ρ); dx = 0.01): the relative
// velocity of the halves' centres of mass over its initial 2 m/s ("retained"), how far the centres
// of mass moved apart over the free 0.2 m ("opened"), and the gap between the innermost particles
// (printed only: the particles at the interface share nodes with the other half in the first step
// and are left behind, also by the explicit integrator). The explicit integrator on the same
// scenes is the reference for what the particle–grid transfer alone takes.
#include "../support/mechanics_scenes.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <chrono>

namespace caldera {
using namespace caldera::testing;
namespace {

struct Separation {
  double retained = 0, opened = 0, gap = 0, freeGap = 0, dtRatio = 0;
  long steps = 0, newton = 0, retries = 0;
};

Separation separate(const std::string& model, bool implicit, double cfl = 0.4, double E = 1.0e7) {
  constexpr double nu = 0.3, rho = 1600, dx = 0.01, mid = 0.3, end = 0.1;
  std::ostringstream os;
  os.precision(17);
  os << "dimension: 2\ndomain: {lower: [0, 0], upper: [0.6, 0.3], dx: " << dx << "}\nkernel: quadratic\n"
     << "time: {end: 1.0, cfl: " << cfl << ", dt_max: 1.0e-2, integrator: " << (implicit ? "implicit" : "explicit") << "}\n"
     << "effects: [mechanics, plasticity]\n"
     << "materials:\n  - {name: sand, model: " << model << ", density: " << rho << ", youngs_modulus: " << E
     << ", poisson_ratio: " << nu << ", friction_angle_deg: 30}\n"
     << "bodies:\n"
     << "  - {shape: box, lower: [0.2, 0.1], upper: [0.3, 0.2], material: sand, particles_per_cell: 4, velocity: [-1, 0]}\n"
     << "  - {shape: box, lower: [0.3, 0.1], upper: [0.4, 0.2], material: sand, particles_per_cell: 4, velocity: [1, 0]}\n"
     << "boundaries: {default: {type: separating}}\noutput: {write: false}\n";
  Simulation<2> sim(PETSC_COMM_SELF, parseScene(os.str(), "implicit-cohesion-" + model));
  std::vector<char> left;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    const long id = ids(sim)[p];
    if (static_cast<long>(left.size()) <= id) left.resize(id + 1, 0);
    left[id] = positions(sim)[p][0] < mid;
  }
  auto measure = [&](double& dv, double& gap, double& spread) {
    const double* mass = sim.particles().data(sim.particles().mass);  // the step sorts the particles
    double mv[2] = {0, 0}, mx[2] = {0, 0}, m[2] = {0, 0}, inner[2] = {-1e300, 1e300};
    for (std::size_t p = 0; p < sim.particles().size(); ++p) {
      const int s = left[ids(sim)[p]] ? 0 : 1;
      const double x = positions(sim)[p][0];
      mv[s] += mass[p] * velocities(sim)[p][0];
      mx[s] += mass[p] * x;
      m[s] += mass[p];
      inner[0] = s == 0 ? std::max(inner[0], x) : inner[0];
      inner[1] = s == 1 ? std::min(inner[1], x) : inner[1];
    }
    dv = mv[1] / m[1] - mv[0] / m[0];
    gap = inner[1] - inner[0];
    spread = mx[1] / m[1] - mx[0] / m[0];
  };
  double dv0, gap0, spread0;
  measure(dv0, gap0, spread0);
  // The explicit stable step of this sand at rest: cfl dx / (|v| + c), c the P-wave speed the
  // particles report at F = I (sqrt((2μ + λ)/ρ) for StVK–Hencky, its 1 % floor for the quartics).
  const double mu = E / (2 * (1 + nu)), lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  const double c = std::sqrt((2 * mu + lambda) / rho), explicitDt = cfl * dx / (1 + c);
  Separation out;
  double dtMin = 1e300;
  while (sim.time() < end - 1e-12) {
    const double dt = std::min(sim.stableTimeStep(), end - sim.time());
    dtMin = std::min(dtMin, sim.stableTimeStep());  // not the last step, cut to end at `end`
    sim.step(dt);  // a solve that fails is retried at dt/2 (printed): not the physics under test
  }
  double dv, gap, spread;
  measure(dv, gap, spread);
  out.retained = dv / dv0;
  out.opened = (spread - spread0) / (dv0 * end);
  out.gap = gap;
  out.freeGap = gap0 + dv0 * end;
  out.dtRatio = dtMin / explicitDt;
  out.steps = sim.steps();
  out.newton = implicit ? sim.newton()->newton : 0;
  out.retries = implicit ? sim.newton()->retries : 0;
  EXPECT_EQ(sim.particlesEscaped(), 0u) << model;
  std::printf("%s cfl %.2f E %.0e %-18s: after %.2f s (%ld steps, smallest %.1f x the explicit step %.2e s of c = %.1f m/s): relative "
              "velocity %.4f of the initial, centres of mass moved apart %.4f of the free %.3f m, gap between the "
              "innermost particles %.4f m (free %.4f m); %ld Newton iterations, %ld retries\n",
              implicit ? "implicit" : "explicit", cfl, E, model.c_str(), end, out.steps, out.dtRatio, explicitDt, c, out.retained, out.opened, dv0 * end, out.gap,
              out.freeGap, out.newton, out.retries);
  return out;
}

TEST(ImplicitCohesion, OnlyTheUnilateralQuarticLetsSandSeparate) {
  const auto start = std::chrono::steady_clock::now();
  const Separation unilateral = separate("unilateral_quartic", true);
  const Separation quartic = separate("quartic", true);
  const Separation hencky = separate("stvk_hencky", true);
  // The same with the explicit integrator (steps of the CFL limit with the wave speed): what the
  // particle–grid transfer alone takes from the separation.
  const Separation unilateralExplicit = separate("unilateral_quartic", false);
  const Separation quarticExplicit = separate("quartic", false);
  const Separation henckyExplicit = separate("stvk_hencky", false);
  std::printf("implicit cohesion: relative velocity kept, implicit / explicit: unilateral_quartic %.4f / %.4f, quartic "
              "%.4f / %.4f, stvk_hencky %.4f / %.4f (%.1f s)\n",
              unilateral.retained, unilateralExplicit.retained, quartic.retained, quarticExplicit.retained,
              hencky.retained, henckyExplicit.retained,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  // Measured (E = 1e7): implicit 0.954, 0.051, 0.000 (centres of mass apart 0.953, 0.126, 0.001 of the
  // free separation); explicit 0.935, 0.935, 0.881.
  for (const Separation* s : {&unilateral, &quartic, &hencky}) EXPECT_GT(s->dtRatio, 20) << "steps far above the explicit one";
  EXPECT_GT(unilateral.retained, 0.90) << "the unilateral quartic separates freely";
  EXPECT_GT(unilateral.retained, unilateralExplicit.retained - 0.02) << "losing no more than the transfer does";
  EXPECT_GT(unilateral.opened, 0.90);
  EXPECT_LT(quartic.retained, 0.2) << "the full quartic holds the halves together";
  EXPECT_LT(hencky.retained, 0.2) << "StVK-Hencky holds the halves together";
  EXPECT_LT(quartic.opened, 0.3);
  EXPECT_LT(hencky.opened, 0.3);
  // The cohesion is the large implicit step's: at the explicit step the same materials separate.
  EXPECT_GT(quarticExplicit.retained, 0.85);
  EXPECT_GT(henckyExplicit.retained, 0.8);
}

}  // namespace
}  // namespace caldera
