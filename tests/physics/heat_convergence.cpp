// A decaying cosine mode in an insulated unit box, theta = prod_a cos(pi x_a) exp(-D pi^2 kappa t /
// (rho c)): observed orders of convergence in space (three resolutions, 2D and 3D) and in time
// (backward Euler 1, BDF2 and Crank-Nicolson 2), asserted with a tolerance.
#include "../support/heat_testing.hpp"

#include <gtest/gtest.h>

namespace caldera {
using namespace heat_testing;
namespace {

constexpr double kPi = 3.14159265358979323846;

template <int D>
double mode(const Vec<D>& x, double t) {
  double v = std::exp(-D * kPi * kPi * t);  // rho c = kappa = 1
  for (int a = 0; a < D; ++a) v *= std::cos(kPi * x[a]);
  return v;
}

// The KSP reads -heat_ksp_rtol when the run starts (KSPSetFromOptions): set it before, and check
// that the solves run at it (the solver's default, 1e-10, would blur the orders asserted below).
template <int D>
void startTight(HeatRun<D>& r) {
  ASSERT_EQ(PetscOptionsSetValue(nullptr, "-heat_ksp_rtol", "1e-13"), 0);
  r.start();
  PetscReal rtol = 0;
  ASSERT_EQ(KSPGetTolerances(r.heat->solver(), &rtol, nullptr, nullptr, nullptr), 0);
  ASSERT_EQ(rtol, 1e-13);
}

// Runs to time tEnd in `steps` steps on cells of size dx; returns the relative L2 particle error
// against the analytic mode, or against `reference` (same particles) when given.
// Same, with the time steps given one by one (they sum to tEnd).
template <int D>
double runSteps(double dx, const std::vector<double>& dts, HeatIntegrator integrator,
                std::vector<double>* out = nullptr, int order = 2) {
  Scene s = scene(D, Vector(D, -0.25), Vector(D, 1.25), dx, order, {{1.0, 1.0, 1.0}});
  s.heat.integrator = integrator;
  s.heat.transfer = HeatTransfer::Flip;
  HeatRun<D> r(PETSC_COMM_WORLD, s);
  addBox<D>(r.comm, r.body, s, Vec<D>::Zero(), Vec<D>::Ones(), 2, [](const Vec<D>&) { return 0; },
            [](const Vec<D>& x) { return mode<D>(x, 0); });
  startTight(r);
  double t = 0;
  for (std::size_t n = 0; n < dts.size(); ++n) {
    r.step(dts[n], static_cast<long>(n), n == 0);
    t += dts[n];
  }
  if (out) out->assign(r.theta(), r.theta() + r.size());
  return r.error([&](const Vec<D>& x) { return mode<D>(x, t); });
}

template <int D>
double run(double dx, int steps, double tEnd, HeatIntegrator integrator, std::vector<double>* out = nullptr,
           const std::vector<double>* reference = nullptr, int order = 2) {
  Scene s = scene(D, Vector(D, -0.25), Vector(D, 1.25), dx, order, {{1.0, 1.0, 1.0}});
  s.heat.integrator = integrator;
  s.heat.transfer = HeatTransfer::Flip;
  HeatRun<D> r(PETSC_COMM_WORLD, s);
  addBox<D>(r.comm, r.body, s, Vec<D>::Zero(), Vec<D>::Ones(), 2, [](const Vec<D>&) { return 0; },
            [](const Vec<D>& x) { return mode<D>(x, 0); });
  startTight(r);
  const double dt = tEnd / steps;
  for (int n = 0; n < steps; ++n) r.step(dt, n, n == 0);
  if (out) out->assign(r.theta(), r.theta() + r.size());
  if (reference) {
    double e = 0, n = 0;
    for (std::size_t p = 0; p < r.size(); ++p) {
      e += std::pow(r.theta()[p] - (*reference)[p], 2);
      n += std::pow((*reference)[p], 2);
    }
    return std::sqrt(e / n);
  }
  return r.error([&](const Vec<D>& x) { return mode<D>(x, tEnd); });
}

double order(double e0, double e1, double ratio) { return std::log(e0 / e1) / std::log(ratio); }

template <int D>
void space(const std::vector<double>& dxs, int kernel, double expected, double tolerance) {
  // Time error kept far below the space error: BDF2 with many steps.
  const double tEnd = 0.5 / (D * kPi * kPi);
  std::vector<double> err;
  for (double dx : dxs) {
    err.push_back(run<D>(dx, 100, tEnd, HeatIntegrator::BDF2, nullptr, nullptr, kernel));
    std::printf("%dD kernel %d dx 1/%g: relative L2 error %.3e\n", D, kernel, 1 / dx, err.back());
  }
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double p = order(err[k - 1], err[k], dxs[k - 1] / dxs[k]);
    std::printf("%dD kernel %d observed space order %.2f\n", D, kernel, p);
    // The coarsest 3D pair (dx = 1/4, four cells per half wave) is pre-asymptotic: only the finer
    // pairs must show the order.
    if (k + 1 == err.size() || D == 2) EXPECT_NEAR(p, expected, tolerance);
    else EXPECT_GT(p, 1.3);
  }
}

}  // namespace

TEST(HeatConvergence, Space2DQuadratic) { space<2>({1.0 / 8, 1.0 / 16, 1.0 / 32, 1.0 / 64}, 2, 2.0, 0.3); }
TEST(HeatConvergence, Space3DQuadratic) { space<3>({1.0 / 4, 1.0 / 8, 1.0 / 16}, 2, 2.0, 0.35); }
TEST(HeatConvergence, Space2DLinear) { space<2>({1.0 / 8, 1.0 / 16, 1.0 / 32}, 1, 2.0, 0.3); }

// Time: self-convergence on a fixed grid (the space error is the same in every run and cancels):
// p = log2(|theta_dt - theta_dt/2| / |theta_dt/2 - theta_dt/4|).
template <int D>
void time(double dx, const std::vector<int>& steps, double tolerance) {
  const double tEnd = 1.0 / (D * kPi * kPi);
  for (const auto& [integrator, expected] :
       std::vector<std::pair<HeatIntegrator, double>>{{HeatIntegrator::BackwardEuler, 1.0}, {HeatIntegrator::BDF2, 2.0}, {HeatIntegrator::CrankNicolson, 2.0}}) {
    std::vector<std::vector<double>> sol(steps.size());
    for (std::size_t k = 0; k < steps.size(); ++k) run<D>(dx, steps[k], tEnd, integrator, &sol[k]);
    std::vector<double> diff;
    for (std::size_t k = 1; k < steps.size(); ++k) {
      double e = 0, n = 0;
      for (std::size_t p = 0; p < sol[k].size(); ++p) {
        e += std::pow(sol[k][p] - sol[k - 1][p], 2);
        n += std::pow(sol[k][p], 2);
      }
      diff.push_back(std::sqrt(e / n));
    }
    for (std::size_t k = 1; k < diff.size(); ++k) {
      const double p = order(diff[k - 1], diff[k], 2.0);
      std::printf("%dD %s steps %d/%d/%d: differences %.3e %.3e, observed time order %.2f\n", D, heatIntegratorName(integrator),
                  steps[k - 1], steps[k], steps[k + 1], diff[k - 1], diff[k], p);
      EXPECT_NEAR(p, expected, tolerance) << heatIntegratorName(integrator);
    }
  }
}


TEST(HeatConvergence, Time2D) { time<2>(1.0 / 16, {5, 10, 20, 40, 80}, 0.2); }
TEST(HeatConvergence, Time3D) { time<3>(1.0 / 8, {5, 10, 20, 40}, 0.25); }

// BDF2 with a dt that changes every step: dt alternates between 1.3 h and 0.7 h (ratios 1.86 and
// 0.54), the cosine mode's analytic initial state. The error against a constant-step BDF2
// reference of 2560 steps (same grid, so the space error cancels) must fall at second order.
// Backward Euler restarts after every dt change would make this first order.
TEST(HeatConvergence, TimeVariableStepBdf2) {
  constexpr int D = 2;
  const double dx = 1.0 / 16, tEnd = 1.0 / (D * kPi * kPi);
  std::vector<double> reference;
  run<D>(dx, 2560, tEnd, HeatIntegrator::BDF2, &reference);
  std::vector<double> err;
  for (int steps : {10, 20, 40, 80}) {
    std::vector<double> dts(steps), sol;
    for (int n = 0; n < steps; ++n) dts[n] = tEnd / steps * (n % 2 == 0 ? 1.3 : 0.7);
    runSteps<D>(dx, dts, HeatIntegrator::BDF2, &sol);
    double e = 0, norm = 0;
    for (std::size_t p = 0; p < sol.size(); ++p) {
      e += std::pow(sol[p] - reference[p], 2);
      norm += std::pow(reference[p], 2);
    }
    err.push_back(std::sqrt(e / norm));
    std::printf("variable-step BDF2, %d steps: relative L2 difference to the reference %.3e\n", steps, err.back());
  }
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double p = order(err[k - 1], err[k], 2.0);
    std::printf("variable-step BDF2 observed time order %.2f\n", p);
    EXPECT_NEAR(p, 2.0, 0.2);
  }
}

}  // namespace caldera
