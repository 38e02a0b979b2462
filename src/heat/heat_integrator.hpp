// Heat's time integrators (docs/heat.md, the table in "The discretisation"): backward Euler,
// variable-step BDF2 (bdf2.hpp) and Crank-Nicolson, as the operator coefM M/dt + coefH H and each
// free node's right-hand side and first guess. Prescribed nodes enter through the lifting
// H_FD theta_D, heat input through h.
#pragma once
#include "heat/bdf2.hpp"
#include "scene/scene.hpp"

namespace caldera {

struct HeatIntegratorStep {
  Bdf2Weights w;            // BDF2's weights; backward Euler's (1, 1, 0) otherwise
  bool bdf2 = false, cn = false;
  double coefM = 1, coefH = 1;

  // BDF2 starts with backward Euler and takes variable-step weights from the ratio to the last dt.
  static HeatIntegratorStep of(HeatIntegrator integrator, double dt, double lastDt, bool haveHistory) {
    HeatIntegratorStep s;
    s.w = Bdf2Weights::of(dt / lastDt, integrator == HeatIntegrator::BDF2 && haveHistory);
    s.bdf2 = s.w.secondOrder();
    s.cn = integrator == HeatIntegrator::CrankNicolson;
    s.coefM = s.w.next;
    s.coefH = s.cn ? 0.5 : 1.0;
    return s;
  }

  // Right-hand side b and first guess x of a free node with thermal mass M, input h and lifting
  // (H_FD theta_D); theta^n, theta^{n-1} (BDF2) and (H_FF theta^n) (Crank-Nicolson):
  //   BE:   M/dt theta^n                                 + h - H_FD theta_D
  //   BDF2: M/dt ((1+w) theta^n - w^2/(1+w) theta^{n-1}) + h - H_FD theta_D
  //   CN:   M/dt theta^n - H_FF theta^n / 2              + h - H_FD theta_D
  // The first guess is theta^n, for BDF2 extrapolated to t^{n+1}.
  void node(double M, double dt, double h, double lift, double theta, double previous, double Htheta, double& b,
            double& x) const {
    double r = h - lift;
    if (bdf2) r += M / dt * (w.current * theta - w.previous * previous);
    else r += M / dt * theta;
    if (cn) r -= 0.5 * Htheta;
    b = r;
    x = bdf2 ? w.extrapolate(theta, previous) : theta;
  }
};

}  // namespace caldera
