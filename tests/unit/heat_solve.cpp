// The heat step on one rank: energy conservation of insulated bodies (every integrator and
// transfer), matrix-free = assembled, reuse of the static operator, energy balance of sources and
// wall fluxes, fixed-temperature regions, the failure diagnostic, and the PETSc options files.
#include "core/error.hpp"
#include "../support/heat_testing.hpp"
#include "heat/temperature_limiter.hpp"

#include <gtest/gtest.h>

namespace caldera {
using namespace heat_testing;
namespace {

// A two-material body in a 1 m box with a temperature field the grid resolves (FLIP keeps any
// sub-grid part for ever, by design) plus a little sub-grid roughness.
template <int D>
void fill(HeatRun<D>& r, double dx = 1.0 / 16) {
  const Vec<D> lo = Vec<D>::Constant(0.25), hi = Vec<D>::Constant(0.75);
  addBox<D>(r.comm, r.body, r.s, lo, hi, 2, [](const Vec<D>& x) { return x[1] < 0.5 ? 0 : 1; },
            [](const Vec<D>& x) { return 1 + 0.5 * std::sin(9 * x[0] + 7 * x[1] * x[1]) + 0.01 * std::sin(90 * x[0]); });
}

template <int D>
Scene boxScene(HeatIntegrator integrator, HeatTransfer transfer, int order = 2, double dx = 1.0 / 16) {
  Scene s = scene(D, Vector(D, 0.0), Vector(D, 1.0), dx, order, {{1000, 800, 2.0}, {2500, 500, 20.0}});
  s.heat.integrator = integrator;
  s.heat.transfer = transfer;
  s.heat.flip_blend = 0.7;
  return s;
}

double explicitLimit(double rho, double c, double kappa, double dx, int D) { return rho * c * dx * dx / (2 * D * kappa); }

template <int D>
double variance(HeatRun<D>& r) {
  double m[3] = {0, 0, 0};
  for (std::size_t p = 0; p < r.size(); ++p) {
    m[0] += 1;
    m[1] += r.theta()[p];
    m[2] += r.theta()[p] * r.theta()[p];
  }
  MPI_Allreduce(MPI_IN_PLACE, m, 3, MPI_DOUBLE, MPI_SUM, r.comm);
  return m[2] / m[0] - std::pow(m[1] / m[0], 2);
}

template <int D>
void conservation(HeatIntegrator integrator, HeatTransfer transfer, int order, int heatOrder = 0) {
  Scene s = boxScene<D>(integrator, transfer, order);
  if (heatOrder) s.heat.kernel = static_cast<KernelOrder>(heatOrder);
  HeatRun<D> r(PETSC_COMM_WORLD, s);
  fill(r);
  r.start();
  const double E0 = r.energy(), v0 = variance(r);
  const double dt = 10 * explicitLimit(2500, 500, 20, r.s.dx, D);
  for (int n = 0; n < 100; ++n) r.step(dt, n, n == 0);
  const double drift = std::abs(r.energy() - E0) / E0;
  std::printf("%dD %s %s order %d: relative energy drift after 100 steps %.2e, variance %.3g -> %.3g\n", D,
              heatIntegratorName(integrator), heatTransferName(transfer), order, drift, v0, variance(r));
  // One solver tolerance (1e-10 relative) per step at most.
  EXPECT_LT(drift, 100 * 1e-10) << heatIntegratorName(integrator) << " " << heatTransferName(transfer);
  EXPECT_LT(variance(r), 0.5 * v0) << "the temperature did not diffuse";
  const auto range = r.range();
  EXPECT_TRUE(std::isfinite(range[0]) && std::isfinite(range[1]));
}

}  // namespace

TEST(HeatSolve, Conservation2DBackwardEulerFlip) { conservation<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip, 2); }
TEST(HeatSolve, Conservation2DBackwardEulerPic) { conservation<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Pic, 2); }
TEST(HeatSolve, Conservation2DBdf2Blend) { conservation<2>(HeatIntegrator::BDF2, HeatTransfer::Blend, 2); }
TEST(HeatSolve, Conservation2DCrankNicolsonFlip) { conservation<2>(HeatIntegrator::CrankNicolson, HeatTransfer::Flip, 2); }
TEST(HeatSolve, Conservation2DCubicBdf2) { conservation<2>(HeatIntegrator::BDF2, HeatTransfer::Flip, 3); }
TEST(HeatSolve, Conservation2DLinear) { conservation<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip, 1); }
TEST(HeatSolve, Conservation3DBackwardEuler) { conservation<3>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip, 2); }
TEST(HeatSolve, Conservation3DBdf2) { conservation<3>(HeatIntegrator::BDF2, HeatTransfer::Flip, 2); }
// Affine: energy does not depend on the gradients (sum_i N_i (x_i - x_p) = 0); blend 0.7 makes
// the affine P2G run every step. Linear heat under the quadratic grid, and quadratic heat.
TEST(HeatSolve, Conservation2DAffineLinearHeat) { conservation<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Affine, 2, 1); }
TEST(HeatSolve, Conservation2DAffineQuadratic) { conservation<2>(HeatIntegrator::BDF2, HeatTransfer::Affine, 2); }
TEST(HeatSolve, Conservation3DAffineLinearHeat) { conservation<3>(HeatIntegrator::CrankNicolson, HeatTransfer::Affine, 2, 1); }

// The MATSHELL and the assembled matrix are the same operator and give the same temperatures.
TEST(HeatSolve, MatrixFreeMatchesAssembled) {
  for (HeatIntegrator integrator : {HeatIntegrator::BackwardEuler, HeatIntegrator::CrankNicolson, HeatIntegrator::BDF2}) {
    HeatRun<2> a(PETSC_COMM_WORLD, boxScene<2>(integrator, HeatTransfer::Flip));
    Scene sf = boxScene<2>(integrator, HeatTransfer::Flip);
    sf.heat.operator_type = HeatOperator::MatrixFree;
    HeatRun<2> f(PETSC_COMM_WORLD, sf);
    fill(a);
    fill(f);
    a.start();
    f.start();
    // Operator action on a random vector.
    ::Mat Aa = a.heat->operatorMatrix(*a.w.grid, 1.0, 1.0, 0.1), Af = f.heat->operatorMatrix(*f.w.grid, 1.0, 1.0, 0.1);
    ::Vec u, ya, yf;
    MatCreateVecs(Aa, &u, &ya);
    VecDuplicate(ya, &yf);
    PetscRandom rnd;
    PetscRandomCreate(PETSC_COMM_WORLD, &rnd);
    VecSetRandom(u, rnd);
    MatMult(Aa, u, ya);
    MatMult(Af, u, yf);
    PetscReal ny, nd;
    VecNorm(ya, NORM_INFINITY, &ny);
    VecAXPY(yf, -1.0, ya);
    VecNorm(yf, NORM_INFINITY, &nd);
    EXPECT_LT(nd, 1e-13 * ny);
    ::Vec da, df;
    VecDuplicate(ya, &da);
    VecDuplicate(ya, &df);
    MatGetDiagonal(Aa, da);
    MatGetDiagonal(Af, df);
    VecAXPY(df, -1.0, da);
    VecNorm(df, NORM_INFINITY, &nd);
    VecNorm(da, NORM_INFINITY, &ny);
    EXPECT_LT(nd, 1e-13 * ny);
    for (::Vec* v : {&u, &ya, &yf, &da, &df}) VecDestroy(v);
    PetscRandomDestroy(&rnd);
    // Whole steps.
    const double dt = 10 * explicitLimit(2500, 500, 20, a.s.dx, 2);
    for (int n = 0; n < 5; ++n) {
      a.step(dt, n, n == 0);
      f.step(dt, n, n == 0);
    }
    double worst = 0;
    for (std::size_t p = 0; p < a.size(); ++p) worst = std::max(worst, std::abs(a.theta()[p] - f.theta()[p]));
    EXPECT_LT(worst, 1e-8) << heatIntegratorName(integrator);
  }
}

// moved = false reuses the operator; moved = true on unmoved particles rebuilds the same one.
// (PIC: both re-project the particles each step. With FLIP a static grid keeps its nodal state,
// so the two differ by design.)
TEST(HeatSolve, StaticGeometryReusesOperator) {
  HeatRun<2> a(PETSC_COMM_WORLD, boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Pic));
  HeatRun<2> b(PETSC_COMM_WORLD, boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Pic));
  fill(a);
  fill(b);
  a.start();
  b.start();
  const double dt = 5 * explicitLimit(2500, 500, 20, a.s.dx, 2);
  for (int n = 0; n < 4; ++n) {
    const HeatStepReport ra = a.step(dt, n, false), rb = b.step(dt, n, true);
    EXPECT_EQ(ra.reassembled, n == 0);
    EXPECT_TRUE(rb.reassembled);
    EXPECT_GT(ra.iterations, 0);
    EXPECT_GT(ra.unknowns, 0);
  }
  // A new dt changes M/dt: values are reset on the same pattern.
  a.step(2 * dt, 4, false);
  b.step(2 * dt, 4, true);
  for (std::size_t p = 0; p < a.size(); ++p) EXPECT_NEAR(a.theta()[p], b.theta()[p], 1e-12);
}

// Sources and wall fluxes: with backward Euler the energy grows by exactly dt * power per step.
TEST(HeatSolve, SourceAndFluxEnergyBalance) {
  Scene s = boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip);
  s.heat.sources.push_back({{0.3, 0.3}, {0.5, 0.6}, 2e5});
  s.walls[0].heat_flux = 1e4;  // x lower, W/m^2 into the body
  s.walls[3].heat_flux = -3e3;  // y upper, out of the body
  HeatRun<2> r(PETSC_COMM_WORLD, s);
  fill(r);
  r.start();
  // Power: q V of the particles in the source box + eta * face length of the body (0.5 m).
  double qV = 0;
  for (std::size_t p = 0; p < r.size(); ++p) {
    const auto& x = r.x()[p];
    if (x[0] >= 0.3 && x[0] <= 0.5 && x[1] >= 0.3 && x[1] <= 0.6) qV += 2e5 * r.body.P.data(r.body.P.volume0)[p];
  }
  const double power = qV + 1e4 * 0.5 - 3e3 * 0.5;
  const double dt = 0.5;
  double E = r.energy();
  for (int n = 0; n < 10; ++n) {
    r.step(dt, n, n == 0);
    const double E1 = r.energy();
    EXPECT_NEAR(E1 - E, dt * power, 1e-9 * std::abs(E1));
    E = E1;
  }
  // The heated face is warmer than the cooled one.
  double hot = 0, cold = 0;
  int nh = 0, nc = 0;
  for (std::size_t p = 0; p < r.size(); ++p) {
    if (r.x()[p][0] < 0.27) { hot += r.theta()[p]; ++nh; }
    if (r.x()[p][1] > 0.73) { cold += r.theta()[p]; ++nc; }
  }
  EXPECT_GT(hot / nh, cold / nc);
}

// Particles in a heat.fixed box stay at their temperature and heat their neighbours.
TEST(HeatSolve, FixedTemperatureRegion) {
  Scene s = boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip);
  s.heat.fixed.push_back({{0.25, 0.25}, {0.4, 0.75}, 5.0});
  HeatRun<2> r(PETSC_COMM_WORLD, s);
  addBox<2>(r.comm, r.body, r.s, Vec<2>(0.25, 0.25), Vec<2>(0.75, 0.75), 2, [](const Vec<2>&) { return 0; },
            [](const Vec<2>&) { return 1.0; });
  r.start();
  for (int n = 0; n < 20; ++n) r.step(1000.0, n, n == 0);
  for (std::size_t p = 0; p < r.size(); ++p) {
    const auto& x = r.x()[p];
    if (x[0] <= 0.4) EXPECT_EQ(r.theta()[p], 5.0);
    EXPECT_GE(r.theta()[p], 1.0 - 1e-6);
    EXPECT_LE(r.theta()[p], 5.0 + 1e-6);
  }
  const auto range = r.range();
  EXPECT_GT(range[0], 1.2) << "heat did not reach the far side";
}

// A solve that cannot converge throws NumericalError naming the reason, the step and the history.
TEST(HeatSolve, FailureDiagnostic) {
  PetscOptionsSetValue(nullptr, "-heat_ksp_max_it", "2");
  PetscOptionsSetValue(nullptr, "-heat_ksp_rtol", "1e-14");
  HeatRun<2> r(PETSC_COMM_WORLD, boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip));
  fill(r);
  r.start();
  PetscOptionsClearValue(nullptr, "-heat_ksp_max_it");
  PetscOptionsClearValue(nullptr, "-heat_ksp_rtol");
  try {
    r.step(1e3, 41, true);
    FAIL() << "no exception";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("step 41"), std::string::npos) << what;
    EXPECT_NE(what.find("DIVERGED_ITS"), std::string::npos) << what;
    EXPECT_NE(what.find("residual history"), std::string::npos) << what;
  }
}

// Each options file in configs/petsc selects its solver and gives the default's temperatures.
TEST(HeatSolve, OptionsFiles) {
  HeatRun<3> ref(PETSC_COMM_WORLD, boxScene<3>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip, 2, 1.0 / 16));
  fill(ref);
  ref.start();
  const double dt = 100 * explicitLimit(2500, 500, 20, ref.s.dx, 3);
  for (int n = 0; n < 3; ++n) ref.step(dt, n, n == 0);
  for (const char* name : {"jacobi", "gamg", "hypre"}) {
    const std::string path = std::string(CALDERA_SOURCE_DIR) + "/configs/petsc/heat-" + name + ".opts";
    ASSERT_EQ(PetscOptionsInsertFile(PETSC_COMM_WORLD, nullptr, path.c_str(), PETSC_TRUE), 0) << path;
    HeatRun<3> r(PETSC_COMM_WORLD, boxScene<3>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip, 2, 1.0 / 16));
    fill(r);
    r.start();
    PetscOptionsClear(nullptr);
    PC pc;
    KSPGetPC(r.heat->solver(), &pc);
    PCType type;
    PCGetType(pc, &type);
    EXPECT_STREQ(type, std::string(name) == "jacobi" ? PCJACOBI : std::string(name) == "gamg" ? PCGAMG : PCHYPRE);
    const double E0 = r.energy();
    int its = 0;
    for (int n = 0; n < 3; ++n) its += r.step(dt, n, n == 0).iterations;
    EXPECT_LT(std::abs(r.energy() - E0), 3e-10 * E0) << name;
    double worst = 0;
    for (std::size_t p = 0; p < r.size(); ++p) worst = std::max(worst, std::abs(r.theta()[p] - ref.theta()[p]));
    EXPECT_LT(worst, 1e-7) << name;
    std::printf("%-7s %d iterations in 3 steps\n", name, its);
  }
}

}  // namespace caldera

namespace caldera {
// Moving particles: the grid is re-activated and the operator rebuilt every step; energy stays.
TEST(HeatSolve, MovingBodyConservesEnergy) {
  for (const char* integrator : {"backward_euler", "bdf2", "crank_nicolson", "affine"}) {
    // ("affine": backward Euler with the affine transfer and linear heat under the quadratic grid.)
    const bool affine = std::string(integrator) == "affine";
    const auto i = std::find(heatIntegratorNames().begin(), heatIntegratorNames().end(), integrator);
    Scene s = affine ? boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Affine)
                     : boxScene<2>(static_cast<HeatIntegrator>(i - heatIntegratorNames().begin()), HeatTransfer::Flip);
    if (affine) s.heat.kernel = KernelOrder::Linear;
    HeatRun<2> r(PETSC_COMM_WORLD, s);
    fill(r);
    r.start();
    const double E0 = r.energy();
    auto* x = r.body.P.template as<Vec<2>>(r.body.P.x);
    for (int n = 0; n < 30; ++n) {
      for (std::size_t p = 0; p < r.size(); ++p) {  // a slow rotation about the box centre
        const Vec<2> d = x[p] - Vec<2>(0.5, 0.5);
        x[p] += 0.01 * Vec<2>(-d[1], d[0]);
      }
      r.w.grid->activate(x, r.size(), 3, r.w.partition);
      const HeatStepReport rep = r.step(0.5, n, true);
      EXPECT_TRUE(rep.reassembled);
    }
    EXPECT_LT(std::abs(r.energy() - E0) / E0, 30 * 1e-10) << integrator;
  }
}
}  // namespace caldera

namespace caldera {
// The limiter by itself: a 2D body whose temperatures leave [300, 500] K at a few places, on 1 or
// more ranks. After it every particle is inside, sum m c theta is unchanged to round-off, and a
// particle far from every clipped one is untouched (the energy went to the neighbourhood first).
TEST(HeatSolve, LimiterKeepsRangeAndEnergy) {
  HeatRun<2> r(PETSC_COMM_WORLD, boxScene<2>(HeatIntegrator::BackwardEuler, HeatTransfer::Flip));
  addBox<2>(r.comm, r.body, r.s, Vec<2>::Constant(0.25), Vec<2>::Constant(0.75), 2, [](const Vec<2>& x) { return x[1] < 0.5 ? 0 : 1; },
            [](const Vec<2>& x) {
              const double t = 400 + 90 * std::sin(13 * x[0]) * std::cos(11 * x[1]);
              return std::abs(x[0] - 0.3) < 0.02 && std::abs(x[1] - 0.3) < 0.02 ? 300 - 40.0   // a cold dent
                     : std::abs(x[0] - 0.7) < 0.02 && std::abs(x[1] - 0.6) < 0.02 ? 500 + 30.0  // a hot spot
                                                                                   : t;
            });
  r.start();
  const std::size_t n = r.size();
  std::vector<double> mc(n), fixedT(n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t p = 0; p < n; ++p)
    mc[p] = r.body.P.data(r.body.P.mass)[p] * r.s.materials[int(r.body.P.integers(r.body.P.material)[p])].specific_heat;
  auto energy = [&] {
    double e = 0;
    for (std::size_t p = 0; p < n; ++p) e += mc[p] * r.theta()[p];
    MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, r.comm);
    return e;
  };
  const double E0 = energy();
  std::vector<double> before(r.theta(), r.theta() + n), work;
  const LimiterReport rep = limitTemperatures<2, BSpline<2>>(r.comm, *r.w.grid, r.x(), r.w.grid->particleBlock().data(), n,
                                                             mc.data(), fixedT.data(), 300.0, 500.0, r.theta(), work);
  const auto range = r.range();
  std::printf("limiter: %ld clipped, %.3g J moved (%.3g J beyond the neighbourhood), energy change %.2e relative\n",
              rep.clipped, rep.energy, rep.global, std::abs(energy() - E0) / E0);
  EXPECT_GT(rep.clipped, 0);
  EXPECT_GE(range[0], 300.0);
  EXPECT_LE(range[1], 500.0);
  EXPECT_LT(std::abs(energy() - E0) / E0, 1e-14);
  EXPECT_LT(rep.global, 1e-12 * rep.energy) << "the neighbourhood had room: nothing should go further";
  for (std::size_t p = 0; p < n; ++p)  // beyond two stencil half-widths (3 dx) of both spots: untouched
    if ((r.x()[p] - Vec<2>(0.3, 0.3)).norm() > 3.5 * r.s.dx && (r.x()[p] - Vec<2>(0.7, 0.6)).norm() > 3.5 * r.s.dx)
      EXPECT_EQ(r.theta()[p], before[p]);
}
}  // namespace caldera
