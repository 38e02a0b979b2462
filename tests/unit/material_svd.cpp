// The rotation SVD: F = U diag(sigma) V^T, U and V proper rotations, the sign of det F carried by
// the smallest singular value, repeated and tiny singular values handled.
#include <gtest/gtest.h>

#include "material/svd.hpp"
#include "material_random.hpp"

using namespace caldera;
using caldera::testing_support::randomF;
using caldera::testing_support::randomRotation;

namespace {

template <int D>
void expectValid(const Mat<D>& F, const Svd<D>& s, double relTol) {
  const double scale = F.norm();
  EXPECT_LE((s.U * s.sigma.asDiagonal() * s.V.transpose() - F).norm(), relTol * scale) << F;
  EXPECT_LE((s.U.transpose() * s.U - Mat<D>::Identity()).norm(), 1e-13);
  EXPECT_LE((s.V.transpose() * s.V - Mat<D>::Identity()).norm(), 1e-13);
  EXPECT_NEAR(s.U.determinant(), 1.0, 1e-13);
  EXPECT_NEAR(s.V.determinant(), 1.0, 1e-13);
  for (int i = 0; i + 1 < D; ++i) EXPECT_GE(s.sigma(i), std::abs(s.sigma(i + 1)) * (1 - 1e-14));
  for (int i = 0; i + 1 < D; ++i) EXPECT_GE(s.sigma(i), 0);
  if (F.determinant() < 0) {
    EXPECT_LT(s.sigma(D - 1), 0);
  }
}

// svd(F), and svdLanes with F in a batch: lane 5 among other matrices, and lane 0 among different
// ones, which must give bitwise the same result (a particle's SVD does not depend on its batch).
template <int D>
void expectValidSvd(const Mat<D>& F, double relTol = 1e-13) {
  expectValid<D>(F, svd(F), relTol);
  Mat<D> a[8], b[8];
  Svd<D> sa[8], sb[8];
  for (int l = 0; l < 8; ++l) {
    a[l] = Mat<D>::Identity() + 0.1 * l * Mat<D>::Ones();
    b[l] = (1.0 + l) * Mat<D>::Identity();
  }
  a[5] = F;
  b[0] = F;
  svdLanes<D, 8>(a, sa);
  svdLanes<D, 8>(b, sb);
  expectValid<D>(F, sa[5], relTol);
  EXPECT_TRUE(sa[5].U == sb[0].U && sa[5].sigma == sb[0].sigma && sa[5].V == sb[0].V) << "batch-dependent SVD of\n" << F;
}

template <int D>
void randomStates() {
  std::mt19937_64 rng(7 + D);
  for (int k = 0; k < 20000; ++k) {
    Mat<D> F = randomF<D>(rng, 1.0);
    if (k % 2) F.col(0) *= -1;  // inverted
    expectValidSvd<D>(F);
  }
}

template <int D>
void repeatedValues() {
  std::mt19937_64 rng(3);
  const Mat<D> R = randomRotation<D>(rng), Q = randomRotation<D>(rng);
  expectValidSvd<D>(Mat<D>::Identity());
  expectValidSvd<D>(2.5 * Mat<D>::Identity());
  expectValidSvd<D>(Mat<D>::Zero());
  expectValidSvd<D>(R);
  expectValidSvd<D>(-R);  // det < 0 in 3D
  expectValidSvd<D>(R * Q);
  Vec<D> s = Vec<D>::Constant(0.7);
  s(0) = 1.3;  // two equal, one different
  expectValidSvd<D>(R * s.asDiagonal() * Q);
  s = Vec<D>::Constant(0.7);
  s(D - 1) = 0.2;
  expectValidSvd<D>(R * s.asDiagonal() * Q);
  // Reflection through one axis
  Mat<D> P = Mat<D>::Identity();
  P(0, 0) = -1;
  expectValidSvd<D>(P);
  expectValidSvd<D>(R * P);
}

}  // namespace

TEST(MaterialSvd, RandomStates2D) { randomStates<2>(); }
TEST(MaterialSvd, RandomStates3D) { randomStates<3>(); }
TEST(MaterialSvd, RepeatedValuesAndReflections2D) { repeatedValues<2>(); }
TEST(MaterialSvd, RepeatedValuesAndReflections3D) { repeatedValues<3>(); }

TEST(MaterialSvd, RecoversKnownSingularValues) {
  std::mt19937_64 rng(11);
  const Mat<3> R = randomRotation<3>(rng), Q = randomRotation<3>(rng);
  const Vec<3> s(1e3, 1.0, 1e-3);
  const Svd<3> out = svd(Mat<3>(R * s.asDiagonal() * Q));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.sigma(i), s(i), 1e-12 * 1e3);
  EXPECT_NEAR(out.sigma(2) / 1e-3, 1.0, 1e-9);
  const Mat<2> R2 = randomRotation<2>(rng), Q2 = randomRotation<2>(rng);
  const Vec<2> s2(1e6, 5e-7);
  const Svd<2> o2 = svd(Mat<2>(R2 * s2.asDiagonal() * Q2));
  EXPECT_NEAR(o2.sigma(0) / 1e6, 1.0, 1e-14);
  // The stored F itself carries an absolute error ~1e6·eps, so 5e-7 is only known to ~1e-3.
  EXPECT_NEAR(o2.sigma(1) / 5e-7, 1.0, 1e-3);
}

TEST(MaterialSvd, NegativeDeterminantFlipsSmallest) {
  Mat<2> F2;
  F2 << 2, 0, 0, -0.5;
  Svd<2> s2 = svd(F2);
  EXPECT_NEAR(s2.sigma(0), 2, 1e-15);
  EXPECT_NEAR(s2.sigma(1), -0.5, 1e-15);
  Mat<3> F3 = Vec<3>(3, -2, 1).asDiagonal();
  Svd<3> s3 = svd(F3);
  EXPECT_NEAR(s3.sigma(0), 3, 1e-14);
  EXPECT_NEAR(s3.sigma(1), 2, 1e-14);
  EXPECT_NEAR(s3.sigma(2), -1, 1e-14);
}
