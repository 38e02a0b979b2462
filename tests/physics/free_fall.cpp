// Free fall: gravity only, an elastic body far from every wall. With F = I the stress is zero, the
// grid velocity is v + dt g everywhere the body touches, and the G2P gives every particle exactly
// that (partition of unity; C stays 0 because sum grad Phi_i = 0). So the particles follow the
// discrete symplectic-Euler trajectory exactly:
//     v_n = n dt g,    x_n = x_0 + dt^2 g n(n+1)/2,
// checked for every particle after every step to 1e-12 relative (2D and 3D, all three kernels,
// gravity with a horizontal component too).
#include "../support/mechanics_scenes.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

namespace caldera {
using namespace caldera::testing;
namespace {

template <int D>
void freeFall(int order, const std::string& gravity, const char* sphere3D = "center: [0.45, 0.721, 0.503], radius: 0.13",
              double flip = -1) {
  SceneText t;
  t.flipBlend = flip;
  t.dimension = D;
  t.kernel = order;
  t.gravity = true;
  t.gravityVector = gravity;
  t.domain = D == 2 ? "{lower: [0, 0], upper: [1, 1], dx: 0.02}" : "{lower: [0, 0, 0], upper: [1, 1, 1], dx: 0.04}";
  t.materials = jelly();
  t.bodies = D == 2 ? "  - {shape: box, lower: [0.33, 0.61], upper: [0.55, 0.83], material: jelly, particles_per_cell: 4}\n"
                    : std::string("  - {shape: sphere, ") + sphere3D + ", material: jelly}\n";
  const Scene scene = t.parse("free-fall");
  Simulation<D> sim(PETSC_COMM_SELF, scene);
  Vec<D> g;
  for (int a = 0; a < D; ++a) g[a] = scene.gravity[a];
  std::map<long, Vec<D>> x0;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) x0[ids(sim)[p]] = positions(sim)[p];
  const double dt = 0.5 * sim.stableTimeStep();
  ASSERT_GT(dt, 1e-5);
  const int steps = 200;
  double worstV = 0, worstX = 0, worstDisp = 0;
  for (int n = 1; n <= steps; ++n) {
    sim.step(dt);
    const Vec<D> vExact = (n * dt) * g;
    const Vec<D> drop = (dt * dt * 0.5 * n * (n + 1)) * g;
    for (std::size_t p = 0; p < sim.particles().size(); ++p) {
      const Vec<D>& start = x0.at(ids(sim)[p]);
      const Vec<D> xExact = start + drop;
      worstV = std::max(worstV, (velocities(sim)[p] - vExact).norm() / vExact.norm());
      worstX = std::max(worstX, (positions(sim)[p] - xExact).norm() / xExact.norm());
      if (n == steps) worstDisp = std::max(worstDisp, (positions(sim)[p] - xExact).norm() / drop.norm());
    }
  }
  EXPECT_LT(worstV, 1e-12) << D << "D order " << order << " flip " << flip;
  EXPECT_LT(worstX, 1e-12) << D << "D order " << order << " flip " << flip;
  EXPECT_LT(worstDisp, 1e-12) << D << "D order " << order << " flip " << flip << " (relative to the distance fallen)";
  const Totals tot = sim.totals();
  EXPECT_LT(tot.elastic, 1e-20 * tot.kinetic) << "free fall must stay stress-free";
  EXPECT_EQ(sim.particlesEscaped(), 0u);
  const double fallen = (dt * dt * 0.5 * steps * (steps + 1)) * g.norm();
  std::printf("%dD order %d flip %g: %d steps of %.3e s, fell %.4f m: max rel error v %.2e, x %.2e, displacement %.2e\n",
              D, order, flip, steps, dt, fallen, worstV, worstX, worstDisp);
}

TEST(FreeFall, SymplecticEulerTrajectory2D) {
  for (int order = 1; order <= 3; ++order) freeFall<2>(order, "");
  freeFall<2>(2, "[2.5, -9.81]");
}

TEST(FreeFall, SymplecticEulerTrajectory3D) {
  for (int order = 1; order <= 3; ++order) freeFall<3>(order, "");
  freeFall<3>(3, "[1.0, -9.81, -0.7]");
}

// The FLIP part of G2P, beta (v_p - sum N_i v_i^n), is zero for a uniform velocity: the trajectory
// stays exact for every blend.
TEST(FreeFall, SymplecticEulerTrajectoryFlipBlend) {
  for (double flip : {0.5, 0.99, 1.0})
    for (int order = 1; order <= 3; ++order) freeFall<2>(order, "[2.5, -9.81]", "", flip);
  freeFall<3>(2, "[1.0, -9.81, -0.7]", "center: [0.45, 0.721, 0.503], radius: 0.13", 0.99);
}

// Linear kernel, 3D, a lattice-seeded sphere whose particles sit exactly on grid planes
// (z = 14 dx). Round-off moves such a particle to z = 14 dx - eps; its node at z = 13 dx then gets
// weight (and mass) ~eps but the full hat gradient, so its P2G velocity is ~1/eps times the
// round-off stress. With C taken from that velocity, |C| went 1e-13 -> 0.46 -> 5e11 -> inf by
// step ~139 of 200; C from the remapped grid velocity (MUSL, momentum_transfer.hpp) stays exact.
TEST(FreeFall, LinearKernel3DParticlesOnGridPlanes) {
  freeFall<3>(1, "", "center: [0.45, 0.72, 0.5], radius: 0.13");
}

}  // namespace
}  // namespace caldera
