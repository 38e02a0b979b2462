// The assembled heat operator: H symmetric, positive semi-definite, rows summing to zero; M/dt + H
// positive definite; with a linear basis and one particle per cell centre H is the
// finite-difference stencil of spec section 1 (1D through a one-cell-thick strip, 2D, 3D).
#include "../support/heat_testing.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace caldera {
using namespace heat_testing;

namespace {

// The whole matrix on every rank (small test matrices only).
Eigen::MatrixXd dense(::Mat A) {
  PetscInt n, lo, hi;
  MatGetSize(A, &n, nullptr);
  MatGetOwnershipRange(A, &lo, &hi);
  std::vector<double> mine;
  for (PetscInt r = lo; r < hi; ++r) {
    PetscInt nc;
    const PetscInt* cols;
    const PetscScalar* vals;
    MatGetRow(A, r, &nc, &cols, &vals);
    for (PetscInt k = 0; k < nc; ++k) mine.insert(mine.end(), {double(r), double(cols[k]), vals[k]});
    MatRestoreRow(A, r, &nc, &cols, &vals);
  }
  MPI_Comm comm;
  PetscObjectGetComm(reinterpret_cast<PetscObject>(A), &comm);
  int ranks;
  MPI_Comm_size(comm, &ranks);
  int m = static_cast<int>(mine.size());
  std::vector<int> counts(ranks), offsets(ranks, 0);
  MPI_Allgather(&m, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 1; r < ranks; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<double> all(offsets.back() + counts.back());
  MPI_Allgatherv(mine.data(), m, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < all.size(); k += 3) D(long(all[k]), long(all[k + 1])) += all[k + 2];
  return D;
}

template <int D>
void checkProperties(int order, bool jitter) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  const double dx = 0.25;
  Vector lo(D, 0.0), hi(D, 3.0);
  Scene s = scene(D, lo, hi, dx, order, {{1000, 800, 2.0}, {3000, 400, 50.0}});
  Body<D> body;
  const Vec<D> a = Vec<D>::Constant(0.5), b = Vec<D>::Constant(D == 2 ? 2.0 : 1.5);
  addBox<D>(comm, body, s, a, b, 2, [&](const Vec<D>& x) { return x[0] < 1.2 ? 0 : 1; },
            [](const Vec<D>& x) { return x[0]; });
  if (jitter) {  // move the particles off the lattice so no symmetry hides an error
    auto* x = body.P.template as<Vec<D>>(body.P.x);
    for (std::size_t p = 0; p < body.P.size(); ++p)
      for (int c = 0; c < D; ++c) x[p][c] += 0.1 * dx * std::sin(7.1 * p + 3.3 * c);
  }
  World<D> w = distribute(comm, s, body.P);
  HeatConduction<D> heat(comm, HeatSetup::of(s), body.P, body.T);
  const Eigen::MatrixXd H = dense(heat.operatorMatrix(*w.grid, 0.0, 1.0, 1.0));
  const double scale = H.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0);
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14 * scale);
  EXPECT_LT(H.rowwise().sum().cwiseAbs().maxCoeff(), 1e-12 * scale);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (H + H.transpose()));
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12 * scale);
  // Constants are in the null space (particle quadrature of MLS gradients may add near-null
  // boundary modes, so only the smallest eigenvalue is pinned).
  EXPECT_LT(std::abs(eig.eigenvalues()[0]), 1e-12 * scale);

  const double dt = 1e-3;
  const Eigen::MatrixXd A = dense(heat.operatorMatrix(*w.grid, 1.0, 1.0, dt));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigA(0.5 * (A + A.transpose()));
  EXPECT_GT(eigA.eigenvalues().minCoeff(), 0);
  // The mass on the diagonal: sum_i M_i = sum_p m_p c_p.
  const double trace = (A - H).trace() * dt;
  double mc = 0;
  for (std::size_t p = 0; p < body.P.size(); ++p)
    mc += body.P.data(body.P.mass)[p] * s.materials[int(body.P.integers(body.P.material)[p])].specific_heat;
  MPI_Allreduce(MPI_IN_PLACE, &mc, 1, MPI_DOUBLE, MPI_SUM, comm);
  EXPECT_NEAR(trace, mc, 1e-12 * mc);
}

}  // namespace

TEST(HeatOperator, Quadratic2D) { checkProperties<2>(2, false); }
TEST(HeatOperator, Quadratic2DJittered) { checkProperties<2>(2, true); }
TEST(HeatOperator, Cubic2DJittered) { checkProperties<2>(3, true); }
TEST(HeatOperator, Linear2DJittered) { checkProperties<2>(1, true); }
TEST(HeatOperator, Quadratic3DJittered) { checkProperties<3>(2, true); }

namespace {

// One particle at each cell centre of an n^D box, linear heat basis, the grid activated for
// `gridOrder` (1: heat only; 2: linear heat under quadratic mechanics). Returns H and each row's node.
template <int D>
std::pair<Eigen::MatrixXd, std::vector<IVec<D>>> cellCentreH(const IVec<D>& cells, double dx, double kappa,
                                                           int gridOrder = 1) {
  MPI_Comm comm = PETSC_COMM_SELF;
  Vector lo(D, 0.0), hi(D);
  for (int a = 0; a < D; ++a) hi[a] = (cells[a] + 3) * dx;
  Scene s = scene(D, lo, hi, dx, 1, {{2.0, 3.0, kappa}});
  s.kernel = static_cast<KernelOrder>(gridOrder);
  Body<D> body;
  Vec<D> a = Vec<D>::Zero(), b;
  for (int c = 0; c < D; ++c) b[c] = cells[c] * dx;
  addBox<D>(comm, body, s, a, b, 1, [](const Vec<D>&) { return 0; }, [](const Vec<D>&) { return 1.0; });
  World<D> w = distribute(comm, s, body.P);
  HeatConduction<D> heat(comm, HeatSetup::of(s), body.P, body.T);
  const Eigen::MatrixXd H = dense(heat.operatorMatrix(*w.grid, 0.0, 1.0, 1.0));
  std::vector<IVec<D>> node(H.rows());
  for (const auto& u : heat.unknowns()) node[u.row] = u.node;
  return {H, node};
}

// The finite-difference Laplacian on the cells, built independently: each cell's 2^(D-1) edges
// along an axis are conductances kappa dx^D / dx^2 / 2^(D-1) (the cell's face area shared by them).
template <int D>
double expectedEntry(const IVec<D>& i, const IVec<D>& j, const IVec<D>& cells, double dx, double kappa) {
  const double edge = kappa * std::pow(dx, D - 2) / std::pow(2.0, D - 1);
  double sum = 0;
  for (int c = 0; c < (1 << D); ++c) {  // the cells around node i: lower corner i - 1 + bits
    IVec<D> cell;
    bool ok = true;
    for (int a = 0; a < D; ++a) {
      cell[a] = i[a] - 1 + ((c >> a) & 1);
      ok &= cell[a] >= 0 && cell[a] < cells[a] && (j[a] == cell[a] || j[a] == cell[a] + 1);
    }
    if (!ok) continue;
    const int differ = (j - i).cwiseAbs().sum();
    if (differ == 0) sum += D * edge;  // one edge along each axis leaves node i in this cell
    else if (differ == 1) sum -= edge;
  }
  return sum;
}

template <int D>
void checkStencil(const IVec<D>& cells, int gridOrder = 1) {
  const double dx = 0.1, kappa = 2.5;
  auto [H, node] = cellCentreH<D>(cells, dx, kappa, gridOrder);
  long nodes = 1;
  for (int a = 0; a < D; ++a) nodes *= cells[a] + 1;
  ASSERT_EQ(H.rows(), nodes);
  double worst = 0;
  for (long r = 0; r < H.rows(); ++r)
    for (long c = 0; c < H.cols(); ++c)
      worst = std::max(worst, std::abs(H(r, c) - expectedEntry<D>(node[r], node[c], cells, dx, kappa)));
  EXPECT_LT(worst, 1e-13 * kappa);
  // The interior row in numbers: 2D 5-point kappa [0 -1 0; -1 4 -1; 0 -1 0]; 3D 7-point
  // kappa dx (6 at the centre, -1 on the faces, 0 on edges and corners).
  for (long r = 0; r < H.rows(); ++r) {
    bool interior = true;
    for (int a = 0; a < D; ++a) interior &= node[r][a] > 0 && node[r][a] < cells[a];
    if (!interior) continue;
    for (long c = 0; c < H.cols(); ++c) {
      const IVec<D> d = node[c] - node[r];
      if (d.cwiseAbs().maxCoeff() > 1) {
        EXPECT_EQ(H(r, c), 0.0);
        continue;
      }
      const int k = d.cwiseAbs().sum();
      const double want = kappa * std::pow(dx, D - 2) * (k == 0 ? 2 * D : k == 1 ? -1 : 0);
      EXPECT_NEAR(H(r, c), want, 1e-13 * kappa) << "offset " << d.transpose();
    }
  }
}

}  // namespace

TEST(HeatOperator, FiniteDifferenceStencil2D) { checkStencil<2>(IVec<2>(6, 5)); }
TEST(HeatOperator, FiniteDifferenceStencil3D) { checkStencil<3>(IVec<3>(4, 3, 5)); }
// heat.kernel linear under a quadratic (and cubic) mechanics grid: the same matrix. The box spans
// several 4-node blocks, so the linear stencil's base block differs from the grid's for some
// particles (heat_stencil.hpp).
TEST(HeatOperator, FiniteDifferenceStencilUnderQuadraticGrid2D) { checkStencil<2>(IVec<2>(9, 7), 2); }
TEST(HeatOperator, FiniteDifferenceStencilUnderQuadraticGrid3D) { checkStencil<3>(IVec<3>(5, 6, 7), 2); }
TEST(HeatOperator, FiniteDifferenceStencilUnderCubicGrid3D) { checkStencil<3>(IVec<3>(5, 6, 7), 3); }

// 1D: on a strip one cell thick, H restricted to fields constant across the strip (R^T H R) is the
// 1D three-point stencil kappa A / dx [-1 2 -1] with A = dx the strip's cross-section, exactly.
TEST(HeatOperator, FiniteDifferenceStencil1DStrip) {
  const int n = 7;
  const double dx = 0.1, kappa = 2.5;
  auto [H, node] = cellCentreH<2>(IVec<2>(n, 1), dx, kappa);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(H.rows(), n + 1);
  for (long r = 0; r < H.rows(); ++r) R(r, node[r][0]) = 1;
  const Eigen::MatrixXd H1 = R.transpose() * H * R;
  Eigen::MatrixXd want = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i < n; ++i) {  // cell i joins nodes i and i+1 with conductance kappa A / dx
    want(i, i) += kappa;
    want(i + 1, i + 1) += kappa;
    want(i, i + 1) -= kappa;
    want(i + 1, i) -= kappa;
  }
  EXPECT_LT((H1 - want).cwiseAbs().maxCoeff(), 1e-13 * kappa);
  EXPECT_NEAR(H1(3, 3), 2 * kappa, 1e-13);
  EXPECT_NEAR(H1(3, 2), -kappa, 1e-13);
}

}  // namespace caldera
