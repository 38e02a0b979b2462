// A rotation drawn uniformly (Haar) from QR of a Gaussian matrix: the random trial states of the
// material point driver's benchmark and of bench_return_mapping.
#pragma once
#include <random>

#include "core/types.hpp"

namespace caldera {

template <int D>
Mat<D> randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Mat<D> A;
  for (int i = 0; i < D * D; ++i) A.data()[i] = n(rng);
  Eigen::HouseholderQR<Mat<D>> qr(A);
  Mat<D> Q = qr.householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1;
  return Q;
}

}  // namespace caldera
