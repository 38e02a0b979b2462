// Shared random states for the material tests (header only; not a test executable).
#pragma once
#include <random>

#include "core/types.hpp"

namespace caldera::testing_support {

template <int D>
inline Mat<D> randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Mat<D> A;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) A(i, j) = n(rng);
  Eigen::HouseholderQR<Mat<D>> qr(A);
  Mat<D> Q = qr.householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1;
  return Q;
}

// F = R1 diag(exp(h)) R2 with h uniform in [-spread, spread].
template <int D>
inline Mat<D> randomF(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  Vec<D> h;
  for (int i = 0; i < D; ++i) h(i) = u(rng);
  return randomRotation<D>(rng) * h.array().exp().matrix().asDiagonal() * randomRotation<D>(rng);
}

template <int D>
inline Vec<D> randomVec(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  Vec<D> h;
  for (int i = 0; i < D; ++i) h(i) = u(rng);
  return h;
}

}  // namespace caldera::testing_support
