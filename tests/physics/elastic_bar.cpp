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
double barPeriod(const std::string& model, double& expected) {
  SceneText t;
  t.dimension = D;
  t.kernel = 2;
  t.materials = jelly(model, kE, kNu, kRho);
  t.boundaries = "{default: {type: slip}}";
  if constexpr (D == 2) {
    t.domain = "{lower: [0, 0], upper: [1.6, 0.6], dx: 0.02}";
    t.bodies = "  - {shape: box, lower: [0.3, 0.25], upper: [1.3, 0.35], material: jelly, particles_per_cell: 4}\n";
  } else {
    t.domain = "{lower: [0, 0, 0], upper: [1.6, 0.5, 0.5], dx: 0.025}";
    t.bodies = "  - {shape: box, lower: [0.3, 0.2, 0.2], upper: [1.3, 0.3, 0.3], material: jelly}\n";
  }
  const Scene scene = t.parse("bar");
  Simulation<D> sim(PETSC_COMM_SELF, scene);
  const double mu = kE / (2 * (1 + kNu)), lambda = kE * kNu / ((1 + kNu) * (1 - 2 * kNu));
  const double Ebar = D == 3 ? kE : 4 * mu * (lambda + mu) / (lambda + 2 * mu);
  const double c = std::sqrt(Ebar / kRho);
  expected = 2 * kL / c;

  const double v0 = 0.02 * c * 0.25;  // peak strain v0/c = 0.5 %
  const double k = M_PI / kL;
  std::vector<char> left;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    const double x = positions(sim)[p][0] - kLeft;
    velocities(sim)[p] = Vec<D>::Zero();
    velocities(sim)[p][0] = v0 * std::cos(k * x);
    Mat<D>& C = field(sim, "C")[p];
    C.setZero();
    C(0, 0) = -v0 * k * std::sin(k * x);
    const long id = std::lround(ids(sim)[p]);
    if (static_cast<long>(left.size()) <= id) left.resize(id + 1, 0);
    left[id] = x < 0.5 * kL;
  }
  auto leftVelocity = [&] {
    double mv = 0, m = 0;
    const double* mass = sim.particles().data(sim.particles().mass);
    for (std::size_t p = 0; p < sim.particles().size(); ++p)
      if (left[std::lround(ids(sim)[p])]) {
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

TEST(ElasticBar, FirstLongitudinalMode2DFixedCorotated) { checkBar<2>("fixed_corotated"); }
TEST(ElasticBar, FirstLongitudinalMode2DNeoHookean) { checkBar<2>("neo_hookean"); }
TEST(ElasticBar, FirstLongitudinalMode3DFixedCorotated) { checkBar<3>("fixed_corotated"); }

}  // namespace
}  // namespace caldera
