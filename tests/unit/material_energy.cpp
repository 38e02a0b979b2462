// Energies: τ̂ = ∂ψ/∂h and P = ∂ψ/∂F by central finite differences, τ = P F^T, the unilateral
// model never pulls, wave speeds from the current tangent, model names.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "material/elasticity.hpp"
#include "material/return_mapping.hpp"
#include "material_random.hpp"

using namespace caldera;
using caldera::testing_support::randomF;
using caldera::testing_support::randomVec;

namespace {

const Model kHencky[] = {Model::StvkHencky, Model::Quartic, Model::UnilateralQuartic};
const Model kAll[] = {Model::StvkHencky, Model::Quartic, Model::UnilateralQuartic, Model::FixedCorotated,
                      Model::NeoHookean};

template <int D>
void principalStressIsEnergyDerivative(Model m) {
  const Elasticity e{m, 1.3, 0.7};
  std::mt19937_64 rng(100 + D);
  for (int k = 0; k < 500; ++k) {
    const Vec<D> h = randomVec<D>(rng, 0.8);
    const Vec<D> tau = henckyKirchhoff<D>(e, h);
    const Mat<D> T = henckyTangent<D>(e, h).matrix();
    const double eps = 1e-6;
    for (int i = 0; i < D; ++i) {
      Vec<D> hp = h, hm = h;
      hp(i) += eps, hm(i) -= eps;
      const double fd = (henckyEnergy<D>(e, hp) - henckyEnergy<D>(e, hm)) / (2 * eps);
      EXPECT_NEAR(tau(i), fd, 1e-7 * (1 + tau.cwiseAbs().maxCoeff())) << modelName(m) << " h=" << h.transpose();
      // and the tangent is the derivative of τ̂
      const Vec<D> dfd = (henckyKirchhoff<D>(e, hp) - henckyKirchhoff<D>(e, hm)) / (2 * eps);
      EXPECT_LE((T.col(i) - dfd).norm(), 1e-6 * (1 + T.norm())) << modelName(m);
    }
  }
}

template <int D>
void piolaIsEnergyDerivative(Model m) {
  const Elasticity e{m, 1.3, 0.7};
  std::mt19937_64 rng(200 + D);
  for (int k = 0; k < 300; ++k) {
    const Mat<D> F = randomF<D>(rng, 0.6);
    const Mat<D> P = firstPiola<D>(e, F);
    const double eps = 1e-6;
    Mat<D> fd;
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) {
        Mat<D> Fp = F, Fm = F;
        Fp(i, j) += eps, Fm(i, j) -= eps;
        fd(i, j) = (energyDensity<D>(e, Fp) - energyDensity<D>(e, Fm)) / (2 * eps);
      }
    EXPECT_LE((P - fd).norm(), 1e-6 * (1 + P.norm())) << modelName(m) << "\nF=" << F << "\nP=" << P << "\nfd=" << fd;
    // Kirchhoff stress is P F^T (and symmetric)
    const Mat<D> tau = kirchhoff<D>(e, F);
    EXPECT_LE((tau - P * F.transpose()).norm(), 1e-12 * (1 + tau.norm())) << modelName(m);
    EXPECT_LE((tau - tau.transpose()).norm(), 1e-12 * (1 + tau.norm()));
  }
}

}  // namespace

TEST(MaterialEnergy, PrincipalStressIsDerivativeOfEnergyInHencky2D) {
  for (Model m : kHencky) principalStressIsEnergyDerivative<2>(m);
}
TEST(MaterialEnergy, PrincipalStressIsDerivativeOfEnergyInHencky3D) {
  for (Model m : kHencky) principalStressIsEnergyDerivative<3>(m);
}
TEST(MaterialEnergy, PiolaIsDerivativeOfEnergyInF2D) {
  for (Model m : kAll) piolaIsEnergyDerivative<2>(m);
}
TEST(MaterialEnergy, PiolaIsDerivativeOfEnergyInF3D) {
  for (Model m : kAll) piolaIsEnergyDerivative<3>(m);
}

TEST(MaterialEnergy, KnownValues) {
  // stvk_hencky on a pure stretch: τ̂ = 2μh + λ tr h exactly.
  const Elasticity e{Model::StvkHencky, 2.0, 3.0};
  const Mat<3> F = Vec<3>(std::exp(0.1), std::exp(-0.2), 1.0).asDiagonal();
  const Mat<3> tau = kirchhoff<3>(e, F);
  EXPECT_NEAR(tau(0, 0), 2 * 2 * 0.1 + 3 * (-0.1), 1e-14);
  EXPECT_NEAR(tau(1, 1), 2 * 2 * -0.2 + 3 * (-0.1), 1e-14);
  EXPECT_NEAR(tau(2, 2), 3 * (-0.1), 1e-14);
  EXPECT_NEAR(energyDensity<3>(e, F), 2 * (0.01 + 0.04) + 1.5 * 0.01, 1e-14);
  // fixed_corotated: τ = 2μ(F - R)F^T + λ(J - 1)J I with a rotated F.
  const Elasticity fc{Model::FixedCorotated, 1.5, 0.5};
  std::mt19937_64 rng(5);
  const Mat<3> G = randomF<3>(rng, 0.4);
  const Svd<3> s = svd(G);
  const Mat<3> R = s.U * s.V.transpose();
  const double J = G.determinant();
  const Mat<3> expect = 2 * 1.5 * (G - R) * G.transpose() + 0.5 * (J - 1) * J * Mat<3>::Identity();
  EXPECT_LE((kirchhoff<3>(fc, G) - expect).norm(), 1e-12);
  EXPECT_NEAR(energyDensity<3>(fc, G), 1.5 * (G - R).squaredNorm() + 0.25 * (J - 1) * (J - 1), 1e-12);
  // quartic: ψ = aμΣh⁴ + aλ/2 (tr h)⁴
  const Elasticity q{Model::Quartic, 1.0, 1.0};
  const Vec<2> h(-0.3, 0.1);
  EXPECT_NEAR(henckyEnergy<2>(q, h), kQuarticA * (0.0081 + 0.0001 + 0.5 * 0.0016), 1e-15);
}

TEST(MaterialEnergy, UnilateralNeverPulls) {
  const Elasticity e{Model::UnilateralQuartic, 1e5, 2e5};
  std::mt19937_64 rng(9);
  double mostTensile = -HUGE_VAL;
  for (int k = 0; k < 100000; ++k) {
    if (k % 2) {
      const Vec<3> tau = principalKirchhoff<3>(e, svd(randomF<3>(rng, 1.5)).sigma);
      mostTensile = std::max(mostTensile, tau.maxCoeff());
    } else {
      const Vec<2> tau = principalKirchhoff<2>(e, svd(randomF<2>(rng, 1.5)).sigma);
      mostTensile = std::max(mostTensile, tau.maxCoeff());
    }
  }
  EXPECT_LE(mostTensile, 0.0);
  // pure extension stores nothing; the quartic model (not unilateral) pulls back
  const Vec<3> h(0.2, 0.1, 0.05);
  EXPECT_EQ(henckyEnergy<3>(e, h), 0.0);
  EXPECT_GT(henckyKirchhoff<3>(Elasticity{Model::Quartic, 1e5, 2e5}, h).minCoeff(), 0.0);
}

TEST(MaterialEnergy, WaveSpeedFromCurrentState) {
  const double rho = 1600;
  const Elasticity st{Model::StvkHencky, 1e6, 2e6};
  const Mat<3> I = Mat<3>::Identity();
  EXPECT_NEAR(waveSpeed<3>(st, I, rho), std::sqrt((2e6 + 2e6 * 3) / rho), 1e-9);
  EXPECT_NEAR(waveSpeed<2>(st, Mat<2>::Identity(), rho), std::sqrt((2e6 + 2e6 * 2) / rho), 1e-9);
  // quartic: zero tangent at zero strain, so the floor applies
  const Elasticity q{Model::Quartic, 1e6, 2e6};
  const double floorSpeed = std::sqrt(kWaveSpeedFloor * (2e6 + 3 * 2e6) / rho);
  EXPECT_NEAR(waveSpeed<3>(q, I, rho), floorSpeed, 1e-9);
  // under 30% hydrostatic compression the tangent is diag(12aμh²) + 6aλ(tr h)² 1 1^T
  const double hc = std::log(0.7);
  const Mat<3> F = 0.7 * I;
  const double k = 12 * kQuarticA * 1e6 * hc * hc + 3 * 6 * kQuarticA * 2e6 * 9 * hc * hc;
  EXPECT_NEAR(waveSpeed<3>(q, F, rho), std::sqrt(k / rho), 1e-9 * std::sqrt(k / rho));
  EXPECT_GT(waveSpeed<3>(q, F, rho), 3 * floorSpeed);
  // the largest eigenvalue of diag + rank one agrees with a dense solver
  std::mt19937_64 rng(2);
  for (int n = 0; n < 100; ++n) {
    PrincipalTangent<3> t{randomVec<3>(rng, 5.0), randomVec<3>(rng, 5.0)(0)};
    Eigen::SelfAdjointEigenSolver<Mat<3>> eig(t.matrix());
    EXPECT_NEAR(largestEigenvalue<3>(t), eig.eigenvalues()(2), 1e-10);
    PrincipalTangent<2> t2{randomVec<2>(rng, 5.0), randomVec<2>(rng, 5.0)(0)};
    Eigen::SelfAdjointEigenSolver<Mat<2>> eig2(t2.matrix());
    EXPECT_NEAR(largestEigenvalue<2>(t2), eig2.eigenvalues()(1), 1e-12);
  }
}

// tau = U diag(tau_hat) U^T is symmetric bit for bit, as stored and as P2G reads it: elastic and
// projected (stress of sand), every model, 2D and 3D.
template <int D>
void kirchhoffIsExactlySymmetric() {
  std::mt19937_64 rng(40 + D);
  const DruckerPrager cone{0.3, std::nullopt};
  for (Model m : kAll)
    for (int k = 0; k < 2000; ++k) {
      const Elasticity e{m, 1.3e6, 0.7e6};
      Mat<D> F = randomF<D>(rng, 0.6);
      const Mat<D> tau = elasticResponse<D>(e, F, 1600).tau;
      ASSERT_TRUE(tau == tau.transpose()) << modelName(m) << "\n" << tau;
      if (!isHencky(m)) continue;
      const Mat<D> projected = projectDeformation<D>(e, cone, F).tau;
      ASSERT_TRUE(projected == projected.transpose()) << modelName(m) << "\n" << projected;
    }
}

TEST(MaterialEnergy, KirchhoffStressIsExactlySymmetric2D) { kirchhoffIsExactlySymmetric<2>(); }
TEST(MaterialEnergy, KirchhoffStressIsExactlySymmetric3D) { kirchhoffIsExactlySymmetric<3>(); }

TEST(MaterialEnergy, ModelNames) {
  EXPECT_EQ(parseHenckyModel("unilateral_quartic"), Model::UnilateralQuartic);
  EXPECT_STREQ(modelName(Model::FixedCorotated), "fixed_corotated");
  for (Model m : kHencky) EXPECT_EQ(parseHenckyModel(modelName(m)), m);
  try {
    parseHenckyModel("sand");
    FAIL() << "no throw";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("stvk_hencky, quartic, unilateral_quartic"), std::string::npos);
  }
  EXPECT_THROW(parseHenckyModel("neo_hookean"), InputError);
  EXPECT_THROW(validate(Elasticity{Model::Quartic, -1, 0}), InputError);
  EXPECT_THROW(validate(Elasticity{Model::Quartic, 1, NAN}), InputError);
}
