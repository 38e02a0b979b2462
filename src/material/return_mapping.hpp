// Drucker–Prager return mapping in principal Hencky strain space (spec §2.3), 2D and 3D, for the
// three Hencky models. Order: elastic, tip, projected. The projection keeps tr h and moves along
// the deviatoric ray h = p 1 + s d_trial, s in [0, 1].
#pragma once
#include <cassert>
#include <cmath>

#include "material/drucker_prager.hpp"
#include "material/hencky.hpp"
#include "material/svd.hpp"

namespace caldera {

enum class ReturnCase : int { Elastic = 0, Tip = 1, Projected = 2 };

inline const char* caseName(ReturnCase c) {
  switch (c) {
    case ReturnCase::Elastic: return "elastic";
    case ReturnCase::Tip: return "tip";
    default: return "projected";
  }
}

template <int D>
struct Projection {
  Vec<D> h;            // projected principal Hencky strain
  ReturnCase kind;
  int iterations;      // yield-function evaluations of the root solve (0 unless it ran)
  Vec<D> tau;          // principal Kirchhoff stress at h (saves the caller a re-evaluation)
};

// A trial state with y <= kInsideTolerance · Σ|τ̂| is inside: a projected state, whose y is
// round-off, then stays exactly where it is when projected again.
inline constexpr double kInsideTolerance = 1e-13;
inline constexpr double kRootTolerance = 1e-14;  // |y| <= this · Σ|τ̂| ends the root solve
inline constexpr int kMaxReturnIterations = 200;  // never reached: bisection halves the bracket

namespace detail {

// y along the ray in scale-free form. With n = d/|d| and t = s |d|/|p| (t_max = |d|/|p| is the
// trial), h = |p| (-1 + t n). Every Hencky τ̂ is positively homogeneous in h and y is homogeneous of
// degree 1 in τ̂, so y(h) = |p|^k y(-1 + t n): the root in t depends only on the direction n, the
// cone and μ/λ, is O(1), and nothing overflows or cancels for extreme |p|.
template <int D>
struct YieldRay {
  const Elasticity& e;
  double alpha;
  Vec<D> n;

  // Returns y(t); dy/dt and the stress scale Σ|τ̂| through the pointers.
  double operator()(double t, double& dy, double& scale) const {
    const Vec<D> h = (t * n).array() - 1.0;
    const Vec<D> tau = henckyKirchhoff<D>(e, h);
    // dτ̂/dt = (∂τ̂/∂h) n; the rank-one part drops because Σ n_i = 0.
    const Vec<D> dtau = henckyTangent<D>(e, h).diag.cwiseProduct(n);
    const double tr = tau.sum(), dtr = dtau.sum();
    const Vec<D> dev = (tau.array() - tr / D).matrix();
    const Vec<D> ddev = (dtau.array() - dtr / D).matrix();
    const double norm = dev.norm();
    dy = (norm > 0 ? dev.dot(ddev) / norm : ddev.norm()) + alpha * dtr;
    scale = tau.cwiseAbs().sum();
    return norm + alpha * tr;
  }
};

}  // namespace detail

// How step 3 finds s: StVK–Hencky's y is linear along the ray, so it has Klár et al.'s closed form;
// Bracketed forces the general solver (the tests check that it reproduces the closed form).
enum class RaySolve { ClosedFormWhenLinear, Bracketed };

// The projection. The general step 3 is a bracketed Newton on t in [0, t_max] (y(0) < 0 < y(t_max)),
// started from the Newton step at t = 0, falling back to bisection (geometric when the bracket spans
// decades) whenever Newton leaves the bracket or stops halving |y|. It cannot fail to converge.
template <int D, RaySolve solve = RaySolve::ClosedFormWhenLinear>
inline Projection<D> projectPrincipal(const Elasticity& e, const DruckerPrager& dp, const Vec<D>& h_trial) {
  assert(isHencky(e.model));
  const Vec<D> tau_trial = henckyKirchhoff<D>(e, h_trial);
  if (dp.yield<D>(tau_trial) <= kInsideTolerance * tau_trial.cwiseAbs().sum())
    return {h_trial, ReturnCase::Elastic, 0, tau_trial};
  const double p = h_trial.sum() / D;
  if (p >= 0) return {Vec<D>::Zero(), ReturnCase::Tip, 0, Vec<D>::Zero()};

  const Vec<D> d = (h_trial.array() - p).matrix();
  const double dnorm = d.norm(), a = -p;
  auto onRay = [&](double t, int iterations) {
    const Vec<D> h = Vec<D>::Constant(p) + (t * a) * (d / dnorm);
    return Projection<D>{h, ReturnCase::Projected, iterations, henckyKirchhoff<D>(e, h)};
  };
  // Equal singular values (d = 0) are inside unless α = 0; then the axis itself is the surface.
  if (!(dnorm > 1e-15 * a)) {
    const Vec<D> h = Vec<D>::Constant(p);
    return {h, ReturnCase::Projected, 0, henckyKirchhoff<D>(e, h)};
  }
  if (solve == RaySolve::ClosedFormWhenLinear && e.model == Model::StvkHencky) {
    // Klár et al. (2016): δγ = |d| + α (dλ + 2μ)/(2μ) tr h_trial, h = h_trial - δγ d/|d|. On the
    // ray h = p 1 + t |p| n: y = 2μ |p| t - α (2μ + dλ) d |p| = 0, so t = α d (2μ + dλ)/(2μ),
    // which is below t_max because the trial is outside (min keeps that under round-off).
    const double t = std::min(dp.alpha * D * (2 * e.mu + D * e.lambda) / (2 * e.mu), dnorm / a);
    return onRay(t, 0);
  }
  const detail::YieldRay<D> y{e, dp.alpha, d / dnorm};
  double lo = 0, hi = dnorm / a, dy, scale;
  int it = 1;
  double f = y(0.0, dy, scale);
  if (f >= 0) return onRay(0.0, it);  // α = 0: the hydrostatic axis is the surface
  double t = dy > 0 ? -f / dy : 0.5 * hi, fOld = f;
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  for (++it; it <= kMaxReturnIterations; ++it) {
    f = y(t, dy, scale);
    if (std::abs(f) <= kRootTolerance * scale) return onRay(t, it);
    (f < 0 ? lo : hi) = t;
    if (hi - lo <= 4e-16 * hi) return onRay(lo, it);  // bracket at round-off: take the inside end
    const double newton = t - f / dy;
    const bool useNewton = dy != 0 && newton > lo && newton < hi && std::abs(f) <= 0.5 * std::abs(fOld);
    fOld = f;
    if (useNewton) {
      t = newton;
    } else {
      t = lo > 0 && hi > 8 * lo ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
      fOld = HUGE_VAL;  // let Newton try again from the bisection point
    }
  }
  return onRay(lo, it - 1);
}

template <int D>
struct PlasticUpdate {
  ReturnCase kind;
  int iterations;
  double psi_trial, psi_projected;   // energy per reference volume before/after (plastic heating)
  double plastic_strain_increment;   // |h_trial - h|_2 in principal Hencky strain
  Mat<D> tau;                        // Kirchhoff stress of the projected state
  Vec<D> fhat;                       // singular values of the new F: waveSpeedFromSigma(e, fhat, ρ0)
};

// The per-particle plasticity step: F = U exp(h_trial) V^T -> U exp(h) V^T, plus τ of the result
// so the next P2G needs no second SVD. On the elastic branch F is left untouched (bitwise), unless
// a singular value was <= 0 (inverted or collapsed F, see henckyStretch), which is then rebuilt.
// s: the SVD of F (the simulation decomposes its particles in vectorised batches).
template <int D>
inline PlasticUpdate<D> projectDeformation(const Elasticity& e, const DruckerPrager& dp, Mat<D>& F, const Svd<D>& s) {
  const Vec<D> h_trial = henckyStrain<D>(s.sigma);
  const Projection<D> pr = projectPrincipal<D>(e, dp, h_trial);
  PlasticUpdate<D> out;
  out.kind = pr.kind;
  out.iterations = pr.iterations;
  out.psi_trial = henckyEnergy<D>(e, h_trial);
  if (pr.kind == ReturnCase::Elastic) {
    out.psi_projected = out.psi_trial;
    out.plastic_strain_increment = 0;
    out.fhat = henckyStretch<D>(s.sigma);
    if (!(s.sigma.minCoeff() > 0)) F = s.U * out.fhat.asDiagonal() * s.V.transpose();
  } else {
    out.psi_projected = henckyEnergy<D>(e, pr.h);
    out.plastic_strain_increment = (h_trial - pr.h).norm();
    out.fhat = pr.h.array().exp().matrix();
    F = s.U * out.fhat.asDiagonal() * s.V.transpose();
  }
  out.tau = s.U * pr.tau.asDiagonal() * s.U.transpose();
  return out;
}

template <int D>
inline PlasticUpdate<D> projectDeformation(const Elasticity& e, const DruckerPrager& dp, Mat<D>& F) {
  return projectDeformation<D>(e, dp, F, svd(F));
}

}  // namespace caldera
