// Variable-step BDF2 (docs/heat.md, "Time integration"). With the step ratio w = dt_n / dt_{n-1},
// the second-order backward difference through theta^{n-1}, theta^n, theta^{n+1} is
//   dtheta/dt(t^{n+1}) ~ [ (1+2w)/(1+w) theta^{n+1} - (1+w) theta^n + w^2/(1+w) theta^{n-1} ] / dt_n,
// which for w = 1 is the constant-step 3/2, 2, 1/2. The weights of theta^n and theta^{n-1} sum to
// the weight of theta^{n+1}, so an insulated body keeps sum M theta exactly for any w.
#pragma once
#include <cmath>

namespace caldera {

struct Bdf2Weights {
  double next = 1, current = 1, previous = 0;  // of theta^{n+1} (matrix), theta^n, theta^{n-1} (right-hand side)
  double ratio = 0;                            // w; 0 for a backward Euler step

  // The largest step ratio for which variable-step BDF2 is zero-stable (Grigorieff): 1 + sqrt 2.
  static constexpr double kMaxRatio = 2.414213562373095;

  // BDF2 weights for ratio w, or backward Euler's (1, 1, 0) when there is no history or w is
  // beyond the stability bound (a short frame-closing step followed by a full one).
  static Bdf2Weights of(double w, bool haveHistory) {
    Bdf2Weights b;
    if (!haveHistory || !(w > 0) || w > kMaxRatio) return b;
    b.ratio = w;
    b.next = (1 + 2 * w) / (1 + w);
    b.current = 1 + w;
    b.previous = w * w / (1 + w);
    return b;
  }
  bool secondOrder() const { return ratio > 0; }
  // Linear extrapolation to t^{n+1}: the first guess of the solve.
  double extrapolate(double current, double previous) const { return current + ratio * (current - previous); }
};

}  // namespace caldera
