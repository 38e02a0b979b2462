// First longitudinal mode of a free-free elastic bar (no gravity, walls far away).
//
// The bar lies along x, length L, thin (thickness h = L/10) with free lateral faces. Its first
// mode is u(x, t) = A cos(pi x / L) sin(w t), w = pi c / L, period T = 2L/c, where c is the 1D
// (bar) wave speed sqrt(E_bar / rho):
//   - 3D: the lateral faces are traction-free in both lateral directions, so the bar carries
//     uniaxial stress and E_bar = E, the Young's modulus of the material.
//   - 2D: Caldera's 2D is plane strain (eps_zz = 0; the Lame parameters are those of the 3D
//     material, docs/scene.md). A thin bar in the plane has a free lateral face in y
//     (sigma_yy = 0) but no strain in z, so sigma_xx = [(lambda + 2mu) - lambda^2/(lambda + 2mu)] eps_xx,
//     E_bar = 4 mu (lambda + mu) / (lambda + 2 mu) = E / (1 - nu^2) (the plane-strain modulus),
//     not E (which would be 4.8 % off at nu = 0.3, more than the tolerance, so the test tells them
//     apart).
// Also: the transfer's energy loss with and without G2P's FLIP part (flip_blend), at two dt.
// Lateral inertia (Rayleigh-Love) shifts the frequency by ~ (nu pi h / L)^2 / 24 < 1e-3 here.
//
// Initial state: v_x = v0 cos(pi (x - x_left) / L), C = grad v (the affine part of the same field),
// F = I. The mean x-velocity of the particles of the left half is proportional to cos(w t); its
// zero crossings (linear interpolation between steps) are T/2 apart. The period is measured over
// two periods and must be within 2 % of 2L/c. Resolution: 2D dx = L/50 (5 cells thick,
// 4 particles per cell), 3D dx = L/40 (4 cells thick, 8 particles per cell); quadratic kernel;
// dt = half the CFL step.
#include "../support/mechanics_scenes.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <chrono>

namespace caldera {
using namespace caldera::testing;
namespace {

constexpr double kE = 1.0e5, kNu = 0.3, kRho = 1000, kL = 1.0, kLeft = 0.3;

template <int D>
Scene barScene(const std::string& model, double flip = -1) {
  SceneText t;
  t.dimension = D;
  t.kernel = 2;
  t.flipBlend = flip;
  t.materials = jelly(model, kE, kNu, kRho);
  t.boundaries = "{default: {type: slip}}";
  if constexpr (D == 2) {
    t.domain = "{lower: [0, 0], upper: [1.6, 0.6], dx: 0.02}";
    t.bodies = "  - {shape: box, lower: [0.3, 0.25], upper: [1.3, 0.35], material: jelly, particles_per_cell: 4}\n";
  } else {
    t.domain = "{lower: [0, 0, 0], upper: [1.6, 0.5, 0.5], dx: 0.025}";
    t.bodies = "  - {shape: box, lower: [0.3, 0.2, 0.2], upper: [1.3, 0.3, 0.3], material: jelly}\n";
  }
  return t.parse("bar");
}

// The bar wave speed c (see the top of the file).
template <int D>
double barSpeed() {
  const double mu = kE / (2 * (1 + kNu)), lambda = kE * kNu / ((1 + kNu) * (1 - 2 * kNu));
  const double Ebar = D == 3 ? kE : 4 * mu * (lambda + mu) / (lambda + 2 * mu);
  return std::sqrt(Ebar / kRho);
}

// The first mode's velocity v0 cos(pi x / L) with C its gradient, F = I.
template <int D>
void seedFirstMode(Simulation<D>& sim, double v0) {
  const double k = M_PI / kL;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    const double x = positions(sim)[p][0] - kLeft;
    velocities(sim)[p] = Vec<D>::Zero();
    velocities(sim)[p][0] = v0 * std::cos(k * x);
    Mat<D>& C = field(sim, "C")[p];
    C.setZero();
    C(0, 0) = -v0 * k * std::sin(k * x);
  }
}

template <int D>
double barPeriod(const std::string& model, double& expected) {
  Simulation<D> sim(PETSC_COMM_SELF, barScene<D>(model));
  const double c = barSpeed<D>();
  expected = 2 * kL / c;

  const double v0 = 0.02 * c * 0.25;  // peak strain v0/c = 0.5 %
  seedFirstMode(sim, v0);
  std::vector<char> left;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    const long id = ids(sim)[p];
    if (static_cast<long>(left.size()) <= id) left.resize(id + 1, 0);
    left[id] = positions(sim)[p][0] - kLeft < 0.5 * kL;
  }
  auto leftVelocity = [&] {
    double mv = 0, m = 0;
    const double* mass = sim.particles().data(sim.particles().mass);
    for (std::size_t p = 0; p < sim.particles().size(); ++p)
      if (left[ids(sim)[p]]) {
        mv += mass[p] * velocities(sim)[p][0];
        m += mass[p];
      }
    return mv / m;
  };
  const double dt = 0.5 * sim.stableTimeStep();
  std::vector<double> crossings;
  double previous = leftVelocity(), time = 0;
  EXPECT_GT(previous, 0.5 * v0);
  while (crossings.size() < 5 && time < 3 * expected) {
    sim.step(dt);
    time += dt;
    const double now = leftVelocity();
    if ((previous > 0) != (now > 0)) crossings.push_back(time - dt * now / (now - previous));
    previous = now;
  }
  EXPECT_EQ(sim.particlesEscaped(), 0u);
  if (crossings.size() < 5) {
    ADD_FAILURE() << "only " << crossings.size() << " zero crossings in " << time << " s";
    return 0;
  }
  // crossings at T/4, 3T/4, 5T/4, 7T/4, 9T/4: period from the first to the last (two periods),
  // and the phase of the first.
  const double T = (crossings[4] - crossings[0]) / 2;
  EXPECT_NEAR(crossings[0], T / 4, 0.02 * T) << "phase of the first crossing";
  return T;
}

template <int D>
void checkBar(const std::string& model) {
  const auto start = std::chrono::steady_clock::now();
  double expected = 0;
  const double T = barPeriod<D>(model, expected);
  const double err = (T - expected) / expected;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%dD %s bar: period %.5f s, analytic 2L/c = %.5f s, error %+.3f %% (%.1f s wall)\n", D,
              model.c_str(), T, expected, 100 * err, seconds);
  EXPECT_LT(std::abs(err), 0.02) << D << "D " << model;
}

// The transfer's loss per step. APIC (flip_blend 0) damps the non-affine part of the velocity by a
// fixed fraction every particle-grid round trip, so the energy left after a fixed time falls as dt
// shrinks; a FLIP part (beta = 0.99) keeps most of it and makes it nearly independent of dt.
// Kinetic + elastic energy of the 2D bar after two periods, at dt = half the CFL step and a quarter
// of that, relative to the initial (kinetic) energy.
double energyLeft(double flip, double dtFactor) {
  Simulation<2> sim(PETSC_COMM_SELF, barScene<2>("fixed_corotated", flip));
  const double c = barSpeed<2>(), T = 2 * kL / c;
  seedFirstMode(sim, 0.02 * c * 0.25);
  const double e0 = sim.totals().kinetic;
  const double dt0 = dtFactor * sim.stableTimeStep();
  const int steps = static_cast<int>(std::ceil(2 * T / dt0));
  const double dt = 2 * T / steps;
  for (int s = 0; s < steps; ++s) sim.step(dt);
  const Totals tot = sim.totals();
  const double left = (tot.kinetic + tot.elastic) / e0;
  std::printf("flip_blend %.2f, %d steps of %.3e s: energy left %.6f\n", flip, steps, dt, left);
  return left;
}

TEST(ElasticBar, FlipPartLosesLessAndIndependentOfDt) {
  // losses 1 - energy left; measured: APIC 2.9e-3 -> 5.2e-3 (x1.8), beta 0.99 1.8e-3 -> 1.9e-3
  const double apic = 1 - energyLeft(0, 0.5), apicFine = 1 - energyLeft(0, 0.125);
  const double flip = 1 - energyLeft(0.99, 0.5), flipFine = 1 - energyLeft(0.99, 0.125);
  EXPECT_GT(apicFine, 1.4 * apic) << "APIC's loss grows with the number of steps";
  EXPECT_LT(flipFine, 0.6 * apicFine) << "the FLIP part keeps more of the energy at a small dt";
  EXPECT_LT(std::abs(flipFine - flip), 0.2 * flip) << "with the FLIP part the loss hardly depends on dt";
  EXPECT_GT(flipFine, 0) << "no energy gained";
}

TEST(ElasticBar, FirstLongitudinalMode2DFixedCorotated) { checkBar<2>("fixed_corotated"); }
TEST(ElasticBar, FirstLongitudinalMode2DNeoHookean) { checkBar<2>("neo_hookean"); }
TEST(ElasticBar, FirstLongitudinalMode3DFixedCorotated) { checkBar<3>("fixed_corotated"); }

}  // namespace
}  // namespace caldera
