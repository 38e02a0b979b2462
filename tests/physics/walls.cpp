// Wall conditions on the grid (src/physics/grid_velocity.hpp), 2D, quadratic kernel, dx = 0.01:
//   - a stiff block sliding on a separating floor with Coulomb friction mu_f decelerates at mu_f g
//     (slope of a least-squares line through its mean x-velocity, within 3 %), then stays at rest;
//     on a frictionless floor it keeps its speed;
//   - its stopping distance is the same (within 1 %) at 1, 1/4 and 1/16 of the stable step;
//   - a sticky floor stops it (the block only rocks in place);
//   - a separating floor lets a body launched upward leave at its speed and takes no momentum;
//     slip and sticky floors take momentum from it (they act on the nodes of the wall layer);
//   - a block dropped onto a floor of each type: after every step every particle is on the fluid
//     side of the floor's wall plane (y >= 2 dx: the default 3-row layer of the quadratic kernel,
//     nodes 0, 1, 2), none got out of the grid (particlesEscaped() == 0), and the
//     block reached the plane;
//   - the default layer is the kernel's support: 2, 3, 4 node rows for linear, quadratic, cubic;
//   - a body that starts inside a wall layer is an input error.
#include "../support/mechanics_scenes.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>
#include <petscsys.h>

#include <vector>

namespace caldera {
using namespace caldera::testing;
namespace {

constexpr double kG = 9.81;

Scene blockScene(const std::string& floor, bool gravity, const std::string& body) {
  SceneText t;
  t.dimension = 2;
  t.kernel = 2;
  t.gravity = gravity;
  t.domain = "{lower: [0, 0], upper: [1, 0.5], dx: 0.01}";
  t.time = "{end: 1.0, cfl: 0.4, dt_max: 2.0e-4}";
  t.materials = jelly("fixed_corotated", 1.0e6, 0.3);
  t.bodies = body;
  t.boundaries = "{default: {type: slip}, y_lower: " + floor + "}";
  return t.parse("walls");
}

constexpr double kPlane = 0.02;  // the floor's wall plane: through node row 2 (dx = 0.01)

const char* kSlider = "  - {shape: box, lower: [0.2, 0.02], upper: [0.3, 0.07], material: jelly, particles_per_cell: 4, velocity: [1.0, 0]}\n";

struct Mean {
  Vec<2> x, v;
  double ymin;
};
Mean mean(Simulation<2>& sim) {
  Mean m{Vec<2>::Zero(), Vec<2>::Zero(), 1e300};
  const double* mass = sim.particles().data(sim.particles().mass);
  double M = 0;
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    m.x += mass[p] * positions(sim)[p];
    m.v += mass[p] * velocities(sim)[p];
    M += mass[p];
    m.ymin = std::min(m.ymin, positions(sim)[p][1]);
  }
  m.x /= M;
  m.v /= M;
  return m;
}

// Runs to `end`, recording (t, mean vx).
std::vector<std::pair<double, double>> slide(Simulation<2>& sim, double end) {
  std::vector<std::pair<double, double>> out;
  const double dt = sim.stableTimeStep();
  double t = 0;
  while (t < end) {
    sim.step(dt);
    t += dt;
    out.emplace_back(t, mean(sim).v[0]);
  }
  return out;
}

double slope(const std::vector<std::pair<double, double>>& s, double t0, double t1) {
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
  for (auto [t, v] : s)
    if (t >= t0 && t <= t1) {
      n += 1;
      st += t;
      sv += v;
      stt += t * t;
      stv += t * v;
    }
  return (n * stv - st * sv) / (n * stt - st * st);
}

TEST(Walls, CoulombFrictionDeceleratesAtMuG) {
  for (double muf : {0.2, 0.4}) {
    std::ostringstream floor;
    floor << "{type: separating, friction: " << muf << "}";
    Simulation<2> sim(PETSC_COMM_SELF, blockScene(floor.str(), true, kSlider));
    const double stop = 1.0 / (muf * kG);  // time to stop from 1 m/s
    const auto s = slide(sim, stop + 0.1);
    const double a = -slope(s, 0.1 * stop, 0.8 * stop);
    std::printf("friction %.2f: deceleration %.4f m/s^2, mu g = %.4f (%+.2f %%)\n", muf, a, muf * kG,
                100 * (a / (muf * kG) - 1));
    EXPECT_NEAR(a, muf * kG, 0.03 * muf * kG);
    // At rest after the stopping time, and not pushed backwards.
    const Mean end = mean(sim);
    EXPECT_LT(std::abs(end.v[0]), 0.02) << "still sliding after the stopping time";
    EXPECT_GT(end.x[0] - 0.25, 0.9 * 0.5 / (muf * kG)) << "stopped too early";
    EXPECT_LT(end.x[0] - 0.25, 1.1 * 0.5 / (muf * kG)) << "slid too far";
    EXPECT_GE(end.ymin, kPlane) << "sank into the floor";
    EXPECT_EQ(sim.particlesEscaped(), 0u);
  }
}

// The floor's friction impulse per step is mu |v_n| with v_n ~ g dt on its nodes, so it scales with
// the step: the stopping distance must not depend on how many steps the slide takes (CFL 0.4 down to
// 0.025, 16x the steps). The column collapse's run-out does depend on dt (docs/sand.md,
// "Validation"); this pins that the wall condition is not why.
TEST(Walls, CoulombStoppingDistanceDoesNotDependOnTheTimeStep) {
  const double muf = 0.4, law = 0.5 / (muf * kG);  // v0^2 / (2 mu g), v0 = 1 m/s
  std::vector<double> distance;
  for (double fraction : {1.0, 0.25, 0.0625}) {
    Simulation<2> sim(PETSC_COMM_SELF, blockScene("{type: separating, friction: 0.4}", true, kSlider));
    const double x0 = mean(sim).x[0], dt = fraction * sim.stableTimeStep();
    for (double t = 0; t < 1.0 / (muf * kG) + 0.1; t += dt) sim.step(dt);
    const Mean end = mean(sim);
    distance.push_back(end.x[0] - x0);
    std::printf("dt = %.4f x the stable step: stopping distance %.5f m (v0^2/(2 mu g) = %.5f), final vx %.2e\n",
                fraction, distance.back(), law, end.v[0]);
    EXPECT_LT(std::abs(end.v[0]), 0.02) << "still sliding after the stopping time";
    EXPECT_NEAR(distance.back(), law, 0.05 * law);
  }
  for (double d : distance) EXPECT_NEAR(d, distance[0], 0.01 * distance[0]) << "the stopping distance depends on dt";
}

TEST(Walls, FrictionlessFloorKeepsSpeed) {
  Simulation<2> sim(PETSC_COMM_SELF, blockScene("{type: separating, friction: 0}", true, kSlider));
  const auto s = slide(sim, 0.2);
  const double a = -slope(s, 0.02, 0.2);
  std::printf("frictionless: deceleration %.2e m/s^2, final mean vx %.6f\n", a, s.back().second);
  EXPECT_LT(std::abs(a), 0.01 * 0.2 * kG);
  EXPECT_NEAR(s.back().second, 1.0, 0.01);
}

TEST(Walls, StickyFloorStopsTheBlock) {
  // The bottom is held; the elastic block rocks in place (shear oscillation, v0/omega ~ 1 cm)
  // instead of sliding 0.2 m.
  Simulation<2> sim(PETSC_COMM_SELF, blockScene("{type: sticky}", true, kSlider));
  const Mean start = mean(sim);
  std::map<long, double> bottom;  // x of the bottom row (y < 2.5 dx)
  for (std::size_t p = 0; p < sim.particles().size(); ++p)
    if (positions(sim)[p][1] < 0.025) bottom[ids(sim)[p]] = positions(sim)[p][0];
  ASSERT_FALSE(bottom.empty());
  const double dt = sim.stableTimeStep();
  double centroid = 0, bottomMoved = 0;
  for (double t = 0; t < 0.2; t += dt) {
    sim.step(dt);
    centroid = std::max(centroid, std::abs(mean(sim).x[0] - start.x[0]));
    for (std::size_t p = 0; p < sim.particles().size(); ++p) {
      auto it = bottom.find(ids(sim)[p]);
      if (it != bottom.end()) bottomMoved = std::max(bottomMoved, std::abs(positions(sim)[p][0] - it->second));
    }
  }
  std::printf("sticky: max centroid excursion %.5f m in 0.2 s (free sliding: 0.2 m), bottom row moved <= %.2e m\n",
              centroid, bottomMoved);
  // (The bottom row sits at 2.25 dx, just above the wall plane, so it takes a quarter of its
  // velocity from free nodes and rocks with the block: its excursion is printed, not asserted.)
  EXPECT_LT(centroid, 0.02) << "a sticky floor must stop the block (free sliding: 0.2 m)";
  EXPECT_EQ(sim.particlesEscaped(), 0u);
}

const char* kLauncher = "  - {shape: box, lower: [0.4, 0.02], upper: [0.5, 0.07], material: jelly, particles_per_cell: 4, velocity: [0, 1.0]}\n";

// Launched upward from contact with the floor, no gravity.
Mean launch(const std::string& floor, double end) {
  Simulation<2> sim(PETSC_COMM_SELF, blockScene(floor, false, kLauncher));
  const double dt = sim.stableTimeStep();
  for (double t = 0; t < end; t += dt) sim.step(dt);
  EXPECT_EQ(sim.particlesEscaped(), 0u);
  return mean(sim);
}

// Walls act on grid nodes (the default 3-row layer), so a slip or sticky floor grips only the
// part of a body's stencils that reaches the layer: it cannot hold a body launched away from it,
// but it takes momentum from it, while a separating floor takes none.
TEST(Walls, SeparatingFloorLetsGo) {
  const double end = 0.1;
  const Mean sep = launch("{type: separating, friction: 0.3}", end);
  const Mean slip = launch("{type: slip}", end);
  const Mean sticky = launch("{type: sticky}", end);
  std::printf("launched at 1 m/s for 0.1 s: centroid rise separating %.4f, slip %.4f, sticky %.4f; final vy %.5f %.5f %.5f\n",
              sep.x[1] - 0.045, slip.x[1] - 0.045, sticky.x[1] - 0.045, sep.v[1], slip.v[1], sticky.v[1]);
  EXPECT_NEAR(sep.x[1] - 0.045, end * 1.0, 0.005 * end);
  EXPECT_NEAR(sep.v[1], 1.0, 1e-3) << "a separating floor must take no momentum from a body leaving it";
  EXPECT_NEAR(sep.v[0], 0.0, 1e-12);
  EXPECT_GT(sep.ymin, 0.02 + 0.9 * end) << "the whole body left the floor";
  EXPECT_LT(slip.v[1], 0.99) << "a slip floor removes normal velocity from its nodes";
  EXPECT_LT(sticky.v[1], 0.99) << "a sticky floor removes all velocity from its nodes";
}

TEST(Walls, NoParticleBelowTheFloor) {
  for (const char* floor : {"{type: separating, friction: 0.2}", "{type: slip}", "{type: sticky}"}) {
    SceneText t;
    t.dimension = 2;
    t.gravity = true;
    t.domain = "{lower: [0, 0], upper: [1, 1], dx: 0.01}";
    t.materials = jelly("fixed_corotated", 1.0e5, 0.3);
    t.bodies = "  - {shape: box, lower: [0.3, 0.3], upper: [0.5, 0.45], material: jelly, particles_per_cell: 4, velocity: [0.5, -2.0]}\n";
    t.boundaries = std::string("{default: {type: separating}, y_lower: ") + floor + "}";
    Simulation<2> sim(PETSC_COMM_SELF, t.parse("drop"));
    double ymin = 1, time = 0, lowestCentroid = 1;
    while (time < 0.5) {
      const double dt = sim.stableTimeStep();
      sim.step(dt);
      time += dt;
      const Mean m = mean(sim);
      ymin = std::min(ymin, m.ymin);
      lowestCentroid = std::min(lowestCentroid, m.x[1]);
      ASSERT_GE(ymin, kPlane) << floor << ": a particle ended a step inside the floor's wall layer at t = " << time;
    }
    EXPECT_EQ(sim.particlesEscaped(), 0u) << floor;
    const Mean end = mean(sim);
    std::printf("drop on %s: lowest particle y %.5f (wall plane 2 dx = 0.02), lowest centroid %.4f, centroid %.4f at 0.5 s\n",
                floor, ymin, lowestCentroid, end.x[1]);
    EXPECT_LT(ymin, kPlane + 0.005) << "the block should have reached the floor";
  }
}

TEST(Walls, DefaultLayerIsTheKernelSupport) {
  for (int order = 1; order <= 3; ++order) {
    SceneText t;
    t.dimension = 2;
    t.kernel = order;
    t.domain = "{lower: [0, 0], upper: [1, 1], dx: 0.01}";
    t.materials = jelly();
    t.bodies = "  - {shape: box, lower: [0.4, 0.4], upper: [0.5, 0.5], material: jelly}\n";
    EXPECT_EQ(t.parse("layer").boundary_cells, order + 1) << "kernel order " << order;
  }
}

TEST(Walls, BodyInsideAWallLayerIsAnInputError) {
  SceneText t;
  t.dimension = 2;
  t.domain = "{lower: [0, 0], upper: [1, 1], dx: 0.01}";
  t.materials = jelly();
  t.bodies = "  - {shape: box, lower: [0.4, 0.01], upper: [0.5, 0.1], material: jelly}\n";  // rows at 1.25, 1.75 dx
  try {
    Simulation<2> sim(PETSC_COMM_SELF, t.parse("in-layer"));
    ADD_FAILURE() << "a body behind the floor's wall plane must be an input error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("in-layer:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(": bodies[0]: "), std::string::npos) << e.what();
  }
  t.boundaries = "{cells: 2}";  // the plane at 1 dx
  EXPECT_NO_THROW(Simulation<2>(PETSC_COMM_SELF, t.parse("on-plane")));
}

}  // namespace
}  // namespace caldera
