// Dimension-generic small math: every kernel is written once for D = 2 and D = 3.
#pragma once
#include <Eigen/Dense>
#include <cstdint>

namespace caldera {

using Real = double;
template <int D> using Vec = Eigen::Matrix<Real, D, 1>;
template <int D> using Mat = Eigen::Matrix<Real, D, D>;
template <int D> using IVec = Eigen::Matrix<int, D, 1>;
using Index = std::int64_t;

}  // namespace caldera
