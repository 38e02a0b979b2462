// Drucker–Prager return mapping in principal Hencky strain space (spec §2.3), 2D and 3D, for the
// three Hencky models, with a constant friction or μ(I). Order: elastic, tip, projected (μ(I): a
// dilute state first). The projection keeps tr h and moves along the deviatoric ray
// h = p 1 + s d_trial, s in [0, 1].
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
  double inertial_number = 0;  // μ(I): I of the projection (0 unless projected)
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
// The solve variable x is t, or with μ(I), where the root is in the outer half t > t_max/2, the
// plastic increment w = t_max − t on the unit ray: I ∝ w must keep its relative accuracy when the
// increment is tiny next to t_max, and t when the root is tiny next to t_max.
template <int D>
struct YieldRay {
  const Elasticity& e;
  double alpha;
  Vec<D> n;
  const MuOfI* rate = nullptr;  // μ(I) only: I(w) = rate_scale w/√P(w), see rayInertialScale
  double t_max = 0, rate_scale = 0;
  bool increment = false;        // x = w rather than t

  double rayT(double x) const { return increment ? t_max - x : x; }

  // Returns y(x); dy/dx and the stress scale Σ|τ̂| through the pointers; I at x for μ(I).
  double operator()(double x, double& dy, double& scale, double* inertial = nullptr) const {
    const double t = increment ? t_max - x : x;
    const Vec<D> h = (t * n).array() - 1.0;
    const Vec<D> tau = henckyKirchhoff<D>(e, h);
    // dτ̂/dt = (∂τ̂/∂h) n; the rank-one part drops because Σ n_i = 0.
    const Vec<D> dtau = henckyTangent<D>(e, h).diag.cwiseProduct(n);
    const double tr = tau.sum(), dtr = dtau.sum();
    const Vec<D> dev = (tau.array() - tr / D).matrix();
    const Vec<D> ddev = (dtau.array() - dtr / D).matrix();
    const double norm = dev.norm();
    scale = tau.cwiseAbs().sum();
    if (!rate) {  // constant friction
      dy = (norm > 0 ? dev.dot(ddev) / norm : ddev.norm()) + alpha * dtr;
      return norm + alpha * tr;
    }
    // I(w) = c w/√P and dI/dt = −c/√P − I (dP/dt)/(2P), dP/dt = −(dtr/dt)/D. P <= 0 (no
    // pressure): I = ∞.
    const double w = increment ? x : t_max - x, P = -tr / D;
    double I = 0, dI = 0;
    if (!(P > 0)) {
      I = w > 0 && rate_scale > 0 ? HUGE_VAL : 0.0;
    } else {
      const double root = std::sqrt(P);
      I = rate_scale * w / root;
      dI = -rate_scale / root + I * dtr / (2 * D * P);
    }
    if (inertial) *inertial = I;
    const double a = alphaOfMu(rate->mu(I), D);
    const double dmu = rate->dmu(I);  // 0 at I = ∞
    const double da = dmu > 0 && std::isfinite(dI) ? alphaOfMu(dmu * dI, D) : 0.0;
    dy = (norm > 0 ? dev.dot(ddev) / norm : ddev.norm()) + a * dtr + da * tr;  // dy/dt
    if (increment) dy = -dy;
    return norm + a * tr;
  }
};

// The factor c of I(w) = c w/√P(w) on the ray h = |p|(−1 + (t_max − w) n): the plastic rate is
// γ̇_p = √2 w |p|/dt, the Cauchy pressure is |p|^k P(t)/J with τ̂ homogeneous of degree k
// and J = exp(tr h) (kept by the projection), so c = √2 d √ρ_s |p| √(J/|p|^k)/dt, evaluated in logs.
// dt <= 0 (no step, e.g. the stress of the initial state) gives c = 0: I = 0, the static cone.
inline double rayInertialScale(const MuOfI& law, Model model, double p, int dim, double dt) {
  if (!(dt > 0)) return 0;
  const double a = -p, k = model == Model::StvkHencky ? 1 : 3;
  return std::sqrt(2.0) * law.grain_diameter * std::sqrt(law.grain_density) * a *
         std::exp(0.5 * (dim * p - k * std::log(a))) / dt;
}

}  // namespace detail

// How step 3 finds s: StVK–Hencky's y is linear along the ray, so it has Klár et al.'s closed form;
// Bracketed forces the general solver (the tests check that it reproduces the closed form).
enum class RaySolve { ClosedFormWhenLinear, Bracketed };

// The projection. The general step 3 is a bracketed Newton on t in [0, t_max] (y(0) < 0 < y(t_max);
// with μ(I) on w = t_max − t), started from the Newton step at the axis, falling back to bisection (geometric when the bracket spans
// decades) whenever Newton leaves the bracket or stops halving |y|. It cannot fail to converge.
// dt is the time step, read only by μ(I) (its plastic rate); with μ(I) a state with tr h > 0 (J_E > 1:
// the grains are out of contact, Dunatunga & Kamrin 2015) carries no stress (tip) before the elastic
// test, and the friction is implicit: y(t) = ||dev τ̂|| + α(μ(I(t))) tr τ̂ along the same ray, where
// I(t_max) = 0 (the trial's static cone decides elastic) and y(0) < 0 still bracket the root.
template <int D, RaySolve solve = RaySolve::ClosedFormWhenLinear>
inline Projection<D> projectPrincipal(const Elasticity& e, const DruckerPrager& dp, const Vec<D>& h_trial,
                                      double dt = 0) {
  assert(isHencky(e.model));
  if (dp.mu_of_I && h_trial.sum() > 0) return {Vec<D>::Zero(), ReturnCase::Tip, 0, Vec<D>::Zero()};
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
  if (solve == RaySolve::ClosedFormWhenLinear && e.model == Model::StvkHencky && !dp.mu_of_I) {
    // Klár et al. (2016): δγ = |d| + α (dλ + 2μ)/(2μ) tr h_trial, h = h_trial - δγ d/|d|. On the
    // ray h = p 1 + t |p| n: y = 2μ |p| t - α (2μ + dλ) d |p| = 0, so t = α d (2μ + dλ)/(2μ),
    // which is below t_max because the trial is outside (min keeps that under round-off).
    const double t = std::min(dp.alpha * D * (2 * e.mu + D * e.lambda) / (2 * e.mu), dnorm / a);
    return onRay(t, 0);
  }
  detail::YieldRay<D> y{e, dp.alpha, d / dnorm};
  // The root in x between the inside end (y < 0, the hydrostatic axis) and the outside end (the trial).
  double in = 0, out = dnorm / a, dy, scale;
  if (dp.mu_of_I) {  // which half of the ray holds the root decides the variable (YieldRay)
    y.rate = &*dp.mu_of_I;
    y.t_max = out;
    y.rate_scale = detail::rayInertialScale(*dp.mu_of_I, e.model, p, D, dt);
    const double half = 0.5 * out;
    y.increment = y(half, dy, scale) < 0;
    if (y.increment) in = half, out = 0;  // w from the middle (inside) to the trial
    else out = half;
  }
  double I = 0;
  auto root = [&](double x, int iterations) {
    if (dp.mu_of_I) y(x, dy, scale, &I);
    Projection<D> pr = onRay(y.rayT(x), iterations);
    pr.inertial_number = I;
    return pr;
  };
  int it = dp.mu_of_I ? 2 : 1;  // μ(I) evaluated the middle already
  double f = y(in, dy, scale);
  if (f >= 0) return root(in, it);  // α = 0: the hydrostatic axis is the surface
  double lo = std::min(in, out), hi = std::max(in, out);
  double x = dy != 0 ? in - f / dy : 0.5 * (lo + hi), fOld = f;  // Newton from the axis
  if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
  for (++it; it <= kMaxReturnIterations; ++it) {
    f = y(x, dy, scale);
    if (std::abs(f) <= kRootTolerance * scale) return root(x, it);
    (f < 0 ? in : out) = x;
    lo = std::min(in, out), hi = std::max(in, out);
    if (hi - lo <= 4e-16 * hi) return root(in, it);  // bracket at round-off: take the inside end
    const double newton = x - f / dy;
    const bool useNewton = dy != 0 && newton > lo && newton < hi && std::abs(f) <= 0.5 * std::abs(fOld);
    fOld = f;
    if (useNewton) {
      x = newton;
    } else {
      x = lo > 0 && hi > 8 * lo ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
      fOld = HUGE_VAL;  // let Newton try again from the bisection point
    }
  }
  return root(in, it - 1);
}

template <int D>
struct PlasticUpdate {
  ReturnCase kind;
  int iterations;
  double psi_trial, psi_projected;   // energy per reference volume before/after (plastic heating)
  double plastic_strain_increment;   // |h_trial - h|_2 in principal Hencky strain
  Mat<D> tau;                        // Kirchhoff stress of the projected state
  Vec<D> fhat;                       // singular values of the new F
  Vec<D> h;                          // their Hencky strain: waveSpeedFromStrain(e, h, ρ0)
  double inertial_number = 0;        // μ(I): I of the projection
};

// The per-particle plasticity step: F = U exp(h_trial) V^T -> U exp(h) V^T, plus τ of the result
// so the next P2G needs no second SVD. On the elastic branch F is left untouched (bitwise), unless
// a singular value was <= 0 (inverted or collapsed F, see henckyStretch) or the volume correction
// shifted the trial; then it is rebuilt.
// s: the SVD of F (the simulation decomposes its particles in vectorised batches); dt: the time step
// (μ(I)).
// dilation (the volume correction, null without it): the plastic volume ln J_P a separated state
// stored at the tip. A compression first takes it back without stress (the trial is shifted by
// dilation/D per axis, Tampubolon et al. 2017), so grains that separated re-pack to their contact
// density inelastically instead of pushing back from their dilated spacing (Dunatunga & Kamrin 2015:
// no stress below the packing density). Afterwards it is tr h_start at the tip, 0 on every other
// case. The free compaction does no work (no stress acts while the grains are apart): the energy
// before the projection is the shifted trial's, and none at the tip of a shifted trial. The plastic
// strain increment includes the volume the compaction took back.
template <int D>
inline PlasticUpdate<D> projectDeformation(const Elasticity& e, const DruckerPrager& dp, Mat<D>& F, const Svd<D>& s,
                                           double dt = 0, double* dilation = nullptr) {
  const Vec<D> h_trial = henckyStrain<D>(s.sigma);
  const bool shifted = dilation && *dilation > 0;
  const Vec<D> h_start = shifted ? Vec<D>((h_trial.array() + *dilation / D).matrix()) : h_trial;
  const Projection<D> pr = projectPrincipal<D>(e, dp, h_start, dt);
  if (dilation) *dilation = pr.kind == ReturnCase::Tip ? h_start.sum() : 0.0;
  PlasticUpdate<D> out;
  out.kind = pr.kind;
  out.iterations = pr.iterations;
  out.inertial_number = pr.inertial_number;
  out.psi_trial = shifted && pr.kind == ReturnCase::Tip ? 0.0 : henckyEnergy<D>(e, h_start);
  if (pr.kind == ReturnCase::Elastic && !shifted) {
    out.psi_projected = out.psi_trial;
    out.plastic_strain_increment = 0;
    out.fhat = henckyStretch<D>(s.sigma);
    out.h = h_trial;
    if (!(s.sigma.minCoeff() > 0)) F = s.U * out.fhat.asDiagonal() * s.V.transpose();
  } else {
    out.psi_projected = henckyEnergy<D>(e, pr.h);
    out.plastic_strain_increment = (h_trial - pr.h).norm();
    out.fhat = pr.h.array().exp().matrix();
    out.h = pr.h;
    F = s.U * out.fhat.asDiagonal() * s.V.transpose();
  }
  out.tau = symmetricProduct<D>(s.U, pr.tau);
  return out;
}

template <int D>
inline PlasticUpdate<D> projectDeformation(const Elasticity& e, const DruckerPrager& dp, Mat<D>& F, double dt = 0,
                                           double* dilation = nullptr) {
  return projectDeformation<D>(e, dp, F, svd(F), dt, dilation);
}

}  // namespace caldera
