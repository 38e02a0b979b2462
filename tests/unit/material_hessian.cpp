// ∂²ψ/∂F² of every model (energy_hessian.hpp), 2D and 3D: P and the unprojected H against central
// finite differences of ψ and P, on random, equal, nearly equal and identity stretches; the
// projected H is PSD and is exactly the PSD part of H (so unchanged where H is PSD, changed where
// not); ψ and P agree with energyDensity and firstPiola; hessianProduct is H : dF.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "material/energy_hessian.hpp"
#include "material_random.hpp"

using namespace caldera;
using caldera::testing_support::randomRotation;

namespace {

const Model kAll[] = {Model::FixedCorotated, Model::NeoHookean, Model::StvkHencky, Model::Quartic,
                      Model::UnilateralQuartic};
// (μ, λ): a soft solid and a nearly incompressible one (λ/μ = 20).
const double kLame[][2] = {{1.3, 0.7}, {1.0, 20.0}};

template <int D>
Vec<D * D> vec(const Mat<D>& X) {
  return Eigen::Map<const Vec<D * D>>(X.data());
}

template <int D>
Mat<D> rotated(std::mt19937_64& rng, const Vec<D>& sigma) {
  return randomRotation<D>(rng) * sigma.asDiagonal() * randomRotation<D>(rng);
}

template <int D>
Vec<D> uniformStretches(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Vec<D> s;
  for (int i = 0; i < D; ++i) s(i) = u(rng);
  return s;
}

template <int D>
Vec<D> logUniformStretches(std::mt19937_64& rng, double lo, double hi) {
  return uniformStretches<D>(rng, std::log(lo), std::log(hi)).array().exp().matrix();
}

// Smallest and largest eigenvalue.
template <int D>
std::pair<double, double> spectrum(const FMatrix<D>& H) {
  Eigen::SelfAdjointEigenSolver<FMatrix<D>> eig(H, Eigen::EigenvaluesOnly);
  return {eig.eigenvalues()(0), eig.eigenvalues()(D * D - 1)};
}

// H with its negative eigenvalues set to 0, by a dense eigensolver on all of F-space.
template <int D>
FMatrix<D> densePsdPart(const FMatrix<D>& H) {
  Eigen::SelfAdjointEigenSolver<FMatrix<D>> eig(H);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
}

// ---- finite differences -------------------------------------------------------------------------

// The FD states: stretches uniform in [0.5, 1.5] (compression and tension), two of them equal or
// nearly equal (relative gap 1e-9, 1e-6; in 3D also all three), some unrotated so the equality is
// exact in floating point, pure rotations and F = I. inverted: the smallest one negated, kept
// away from the fold σ_i + σ_j = 0 (fixed corotated only: the other models floor σ <= 0).
template <int D>
std::vector<Mat<D>> fdStates(std::mt19937_64& rng, bool inverted) {
  std::vector<Mat<D>> out;
  auto add = [&](Vec<D> s, bool rotate) {
    if (inverted) {
      s(D - 1) = -0.3 * s(D - 1) / s.maxCoeff();  // |σ| <= 0.45 against >= 0.5: no fold
    }
    out.push_back(rotate ? rotated<D>(rng, s) : Mat<D>(s.asDiagonal()));
  };
  for (int k = 0; k < 200; ++k) add(uniformStretches<D>(rng, 0.5, 1.5), true);
  for (double gap : {0.0, 1e-9, 1e-6})
    for (int k = 0; k < 20; ++k) {
      Vec<D> s = uniformStretches<D>(rng, 0.5, 1.5);
      s(1) = s(0) * (1 + gap);
      add(s, k % 4 != 0);
      if constexpr (D == 3) {
        s(2) = s(0) * (1 - gap);
        if (!inverted) add(s, k % 4 != 0);
      }
    }
  if (!inverted) {
    out.push_back(Mat<D>::Identity());
    for (int k = 0; k < 5; ++k) out.push_back(randomRotation<D>(rng));
  }
  return out;
}

struct FdError {
  double P = 0, H = 0;
};

// Relative errors of P against central differences of ψ (energyDensity) and of the unprojected H
// against central differences of P (firstPiola). Steps relative to the size of an entry of F: 5e-6
// for P (≈ cbrt(eps); ψ is a sum of O(1) terms, round-off eps/step dominates), 1e-6 for H (near
// F = I the quartics' H ~ h² is small against P''', so truncation step² dominates). Errors are
// relative to ‖P‖, ‖H‖, floored at 1e-3 (μ + λ) where those vanish (P at F = I; the quartics' H
// at F = I, the unilateral one's in tension).
template <int D>
FdError fdError(const Elasticity& e, const Mat<D>& F) {
  const EnergyDerivatives<D> d = energyDerivatives<D>(e, F, false);
  const double size = F.norm() / std::sqrt(double(D));
  // central difference of f along entry c of F, step: the step as represented
  auto central = [&](auto f, int c, double step) {
    Mat<D> Fp = F, Fm = F;
    Fp.data()[c] += step, Fm.data()[c] -= step;
    using Value = decltype(f(F));  // evaluated, not an expression of the temporaries
    return Value((f(Fp) - f(Fm)) / (Fp.data()[c] - Fm.data()[c]));
  };
  Mat<D> Pfd;
  FMatrix<D> Hfd;
  for (int c = 0; c < D * D; ++c) {
    Pfd.data()[c] = central([&](const Mat<D>& G) { return energyDensity<D>(e, G); }, c, 5e-6 * size);
    Hfd.col(c) = vec<D>(central([&](const Mat<D>& G) { return firstPiola<D>(e, G); }, c, 1e-6 * size));
  }
  const double floor = 1e-3 * (e.mu + e.lambda);
  return {(d.P - Pfd).norm() / std::max(d.P.norm(), floor), (d.H - Hfd).norm() / std::max(d.H.norm(), floor)};
}

template <int D>
void derivativesMatchFiniteDifferences() {
  std::mt19937_64 rng(40 + D);
  for (Model m : kAll)
    for (const auto& lame : kLame) {
      const Elasticity e{m, lame[0], lame[1]};
      FdError worst;
      for (bool inverted : {false, true}) {
        if (inverted && m != Model::FixedCorotated) continue;
        for (const Mat<D>& F : fdStates<D>(rng, inverted)) {
          const FdError err = fdError<D>(e, F);
          worst.P = std::max(worst.P, err.P), worst.H = std::max(worst.H, err.H);
          ASSERT_LE(err.P, 1e-6) << modelName(m) << " D=" << D << "\nF=\n" << F;
          ASSERT_LE(err.H, 1e-6) << modelName(m) << " D=" << D << "\nF=\n" << F;
        }
      }
      std::printf("  %dD %-18s mu=%-4g lambda=%-4g  max rel FD error  P %.2e  H %.2e\n", D, modelName(m), e.mu,
                  e.lambda, worst.P, worst.H);
    }
}

// ---- projection ---------------------------------------------------------------------------------

// Every kind of state the solver may meet: moderate, strongly compressed, stretched, inverted
// (det < 0, including folded flat: σ_i = -σ_j), equal stretches, and a wide mix.
template <int D>
Mat<D> anyState(std::mt19937_64& rng, int kind) {
  Vec<D> s;
  switch (kind % 6) {
    case 0: s = uniformStretches<D>(rng, 0.5, 1.5); break;
    case 1: s = logUniformStretches<D>(rng, 0.02, 0.5); break;
    case 2: s = logUniformStretches<D>(rng, 1.5, 5.0); break;
    case 3: s = logUniformStretches<D>(rng, 0.05, 3.0), s(0) = -s(0); break;
    case 4:
      s = logUniformStretches<D>(rng, 0.1, 3.0), s(1) = s(0);
      if (kind % 12 == 4) s(1) = -s(1);  // folded flat
      break;
    default: s = logUniformStretches<D>(rng, 0.02, 5.0);
  }
  return rotated<D>(rng, s);
}

struct PsdStats {
  double smallestRatio = HUGE_VAL;  // min over states of λ_min(H_projected) / max |λ(H_projected)|
  double projectionError = 0;       // max ‖H_projected - PSD part of H‖ / ‖H‖
};

// kDense: every how many states the projection is also compared with a dense PSD projection.
constexpr int kDense = 4;

template <int D>
void checkProjection(const Elasticity& e, const Mat<D>& F, bool dense, PsdStats& stats) {
  const FMatrix<D> H = energyDerivatives<D>(e, F, true).H;
  ASSERT_TRUE(H.allFinite()) << modelName(e.model) << "\nF=\n" << F;
  const auto [low, high] = spectrum<D>(H);
  const double size = std::max(std::abs(low), std::abs(high));
  if (size > 0) {
    stats.smallestRatio = std::min(stats.smallestRatio, low / size);
    ASSERT_GE(low, -1e-12 * size) << modelName(e.model) << "\nF=\n" << F;
  }
  if (dense) {
    // The blocks are an orthonormal basis of F-space, so clamping them is the PSD projection.
    const FMatrix<D> Hu = energyDerivatives<D>(e, F, false).H;
    const double err = (H - densePsdPart<D>(Hu)).norm() / std::max(Hu.norm(), 1e-300);
    stats.projectionError = std::max(stats.projectionError, err);
    ASSERT_LE(err, 1e-10) << modelName(e.model) << "\nF=\n" << F;
  }
}

TEST(MaterialHessian, DerivativesMatchFiniteDifferences2D) { derivativesMatchFiniteDifferences<2>(); }
TEST(MaterialHessian, DerivativesMatchFiniteDifferences3D) { derivativesMatchFiniteDifferences<3>(); }

// 1e5 states over all models, both D and both parameter sets.
TEST(MaterialHessian, ProjectedIsPsdAndIsThePsdPart) {
  std::mt19937_64 rng(11);
  PsdStats stats2[5], stats3[5];
  for (int k = 0; k < 50000; ++k) {
    const int model = k % 5;
    const Elasticity e{kAll[model], kLame[(k / 5) % 2][0], kLame[(k / 5) % 2][1]};
    const int kind = k / 10;
    const bool dense = k % kDense == 0;
    checkProjection<2>(e, anyState<2>(rng, kind), dense, stats2[model]);
    checkProjection<3>(e, anyState<3>(rng, kind), dense, stats3[model]);
    if (HasFatalFailure()) return;
  }
  for (int m = 0; m < 5; ++m)
    std::printf("  %-18s smallest λ/|λ|max  2D %.2e  3D %.2e   |projected - dense PSD part|/|H|  2D %.1e  3D %.1e\n",
                modelName(kAll[m]), stats2[m].smallestRatio, stats3[m].smallestRatio, stats2[m].projectionError,
                stats3[m].projectionError);
}

// Where H is PSD the projection leaves it unchanged (to round-off: the compiler may contract the
// two calls differently): stvk_hencky at small tensile strain, and every model at F = I.
template <int D>
void projectionKeepsPsdHessian() {
  std::mt19937_64 rng(60 + D);
  const Elasticity st{Model::StvkHencky, 1.3, 0.7};
  for (int k = 0; k < 1000; ++k) {
    const Mat<D> F = rotated<D>(rng, logUniformStretches<D>(rng, 1.001, 1.05));
    const FMatrix<D> Hu = energyDerivatives<D>(st, F, false).H, Hp = energyDerivatives<D>(st, F, true).H;
    ASSERT_GT(spectrum<D>(Hu).first, 0.0) << F;
    ASSERT_LE((Hp - Hu).norm(), 1e-15 * Hu.norm()) << F;
  }
  for (Model m : kAll) {
    const Elasticity e{m, 1.3, 0.7};
    const Mat<D> I = Mat<D>::Identity();
    const FMatrix<D> Hu = energyDerivatives<D>(e, I, false).H;
    EXPECT_GE(spectrum<D>(Hu).first, -1e-15 * Hu.norm()) << modelName(m);
    EXPECT_LE((energyDerivatives<D>(e, I, true).H - Hu).norm(), 1e-15 * Hu.norm()) << modelName(m);
  }
}
TEST(MaterialHessian, ProjectionKeepsPsdHessian2D) { projectionKeepsPsdHessian<2>(); }
TEST(MaterialHessian, ProjectionKeepsPsdHessian3D) { projectionKeepsPsdHessian<3>(); }

// Under tension with λ = 10μ both fixed corotated (flip: 2μ - λ(J - 1)∏σ_k < 0) and the quartic
// (flip of a uniaxial stretch) lose definiteness: the projection must remove exactly that part.
template <int D>
void projectionChangesIndefiniteHessian() {
  std::mt19937_64 rng(70 + D);
  Vec<D> fc = Vec<D>::Constant(1.2), quartic = Vec<D>::Ones();
  fc(0) = 1.3, quartic(0) = std::exp(0.3);
  for (const auto& [m, s] : {std::pair{Model::FixedCorotated, fc}, std::pair{Model::Quartic, quartic}}) {
    const Elasticity e{m, 1.0, 10.0};
    const Mat<D> F = rotated<D>(rng, s);
    const FMatrix<D> Hu = energyDerivatives<D>(e, F, false).H, Hp = energyDerivatives<D>(e, F, true).H;
    const auto [low, high] = spectrum<D>(Hu);
    EXPECT_LT(low, -1e-2 * high) << modelName(m);
    EXPECT_GE(spectrum<D>(Hp).first, -1e-12 * high) << modelName(m);
    EXPECT_GE((Hp - Hu).norm(), 0.999 * -low) << modelName(m);
    EXPECT_LE((Hp - densePsdPart<D>(Hu)).norm(), 1e-12 * Hu.norm()) << modelName(m);
  }
}
TEST(MaterialHessian, ProjectionChangesIndefiniteHessian2D) { projectionChangesIndefiniteHessian<2>(); }
TEST(MaterialHessian, ProjectionChangesIndefiniteHessian3D) { projectionChangesIndefiniteHessian<3>(); }

// ---- agreement with elasticity.hpp, hessianProduct ------------------------------------------------

template <int D>
void agreesWithElasticity() {
  std::mt19937_64 rng(80 + D);
  for (int k = 0; k < 5000; ++k) {
    const Model m = kAll[k % 5];
    const Elasticity e{m, kLame[k % 2][0], kLame[k % 2][1]};
    const Mat<D> F = anyState<D>(rng, k / 5);
    const EnergyDerivatives<D> d = energyDerivatives<D>(e, F);
    const double psi = energyDensity<D>(e, F);
    ASSERT_NEAR(d.psi, psi, 1e-14 * std::abs(psi)) << modelName(m) << "\nF=\n" << F;
    const Mat<D> P = firstPiola<D>(e, F);
    ASSERT_LE((d.P - P).norm(), 1e-12 * P.norm()) << modelName(m) << "\nF=\n" << F;
    // and the projection does not touch ψ or P
    const EnergyDerivatives<D> u = energyDerivatives<D>(e, F, false);
    ASSERT_NEAR(u.psi, d.psi, 1e-15 * std::abs(psi));
    ASSERT_LE((u.P - d.P).norm(), 1e-15 * P.norm());
  }
}
TEST(MaterialHessian, PsiAndPAgreeWithElasticity2D) { agreesWithElasticity<2>(); }
TEST(MaterialHessian, PsiAndPAgreeWithElasticity3D) { agreesWithElasticity<3>(); }

template <int D>
void hessianProductIsDirectionalDerivative() {
  std::mt19937_64 rng(90 + D);
  std::normal_distribution<double> n;
  for (int k = 0; k < 200; ++k) {
    const Elasticity e{kAll[k % 5], 1.3, 0.7};
    const Mat<D> F = rotated<D>(rng, uniformStretches<D>(rng, 0.5, 1.5));
    Mat<D> dF;
    for (int i = 0; i < D * D; ++i) dF.data()[i] = n(rng);
    const FMatrix<D> H = energyDerivatives<D>(e, F, false).H;
    const Mat<D> dP = hessianProduct<D>(H, dF);
    EXPECT_LE((vec<D>(dP) - H * vec<D>(dF)).norm(), 1e-14 * H.norm() * dF.norm());
    const double t = 1e-6;
    const Mat<D> fd = (firstPiola<D>(e, F + t * dF) - firstPiola<D>(e, F - t * dF)) / (2 * t);
    EXPECT_LE((dP - fd).norm(), 1e-6 * std::max(dP.norm(), 1e-3)) << modelName(e.model);
  }
}
TEST(MaterialHessian, HessianProductIsDirectionalDerivative2D) { hessianProductIsDirectionalDerivative<2>(); }
TEST(MaterialHessian, HessianProductIsDirectionalDerivative3D) { hessianProductIsDirectionalDerivative<3>(); }

}  // namespace
