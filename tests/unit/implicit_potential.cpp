// The implicit momentum solve's pieces on a real grid and particles (mechanics/backward_euler.hpp):
// the gradient of the incremental potential E(v) against central differences of E, the exact
// Hessian product against central differences of the gradient, and the matrix-free product against
// the assembled matrix, for every energy, 2D and 3D, quadratic and cubic kernels, on particles with
// random deformations (including equal singular values: some keep F = I or a pure dilation).
#include "../support/mechanics_scenes.hpp"

#include <random>

using namespace caldera;
using namespace caldera::testing;

namespace {

struct Probe {
  double gradientError = 0, hessianError = 0, formsError = 0;
};

template <int D>
std::string bodyBox() {
  return D == 2 ? "  - {shape: box, lower: [0.3, 0.3], upper: [0.42, 0.42], material: jelly, particles_per_cell: 4}\n"
                : "  - {shape: box, lower: [0.3, 0.3, 0.3], upper: [0.4, 0.4, 0.4], material: jelly, particles_per_cell: 8}\n";
}

template <int D>
Scene implicitScene(const std::string& model, int kernel, const char* hessian) {
  SceneText t;
  t.dimension = D;
  t.domain = D == 2 ? "{lower: [0, 0], upper: [0.8, 0.8], dx: 0.04}" : "{lower: [0, 0, 0], upper: [0.8, 0.8, 0.8], dx: 0.05}";
  t.kernel = kernel;
  t.time = std::string("{end: 1.0, dt_max: 1.0e-2, integrator: implicit, hessian: ") + hessian + "}";
  t.gravity = true;
  t.materials = jelly(model, 1.0e5, 0.3);
  t.bodies = bodyBox<D>();
  return t.parse("implicit_potential");
}

// Random deformations: a rotation times stretches in [0.7, 1.3] (compression and tension); every
// fifth particle a pure dilation (equal singular values), every seventh F = I; random velocities.
template <int D>
void deform(Simulation<D>& sim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  caldera::Mat<D>* F = field<D>(sim, "F");
  caldera::Vec<D>* v = velocities<D>(sim);
  auto rotation = [&] {
    caldera::Mat<D> A;
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) A(i, j) = u(rng);
    caldera::Mat<D> Q = Eigen::HouseholderQR<caldera::Mat<D>>(A).householderQ();
    if (Q.determinant() < 0) Q.col(0) *= -1;
    return Q;
  };
  for (std::size_t p = 0; p < sim.particles().size(); ++p) {
    caldera::Vec<D> s;
    for (int i = 0; i < D; ++i) s[i] = 1 + 0.3 * u(rng);
    if (p % 5 == 0) s.setConstant(s[0]);
    F[p] = p % 7 == 0 ? caldera::Mat<D>::Identity() : caldera::Mat<D>(rotation() * s.asDiagonal() * rotation().transpose());
    for (int i = 0; i < D; ++i) v[p][i] = 0.5 * u(rng);
  }
}

using Values = std::vector<double>;

double dot(const Values& a, const Values& b) {
  double local = 0, global = 0;
  for (std::size_t k = 0; k < a.size(); ++k) local += a[k] * b[k];
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  return global;
}
double norm(const Values& a) { return std::sqrt(dot(a, a)); }
Values axpy(double s, const Values& d, const Values& x) {  // x + s d
  Values y = x;
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += s * d[k];
  return y;
}

template <int D>
Probe probe(const std::string& model, int kernel) {
  Probe out;
  const double dt = 2e-3, h = 1e-6;
  Values products[2], diagonals[2];  // matrix-free and assembled
  for (int form = 0; form < 2; ++form) {
    Simulation<D> sim(PETSC_COMM_WORLD, implicitScene<D>(model, kernel, form == 0 ? "matrix_free" : "assembled"));
    deform<D>(sim, 7);
    sim.momentum()->prepareImplicit(sim.particles(), dt);
    BackwardEuler<D>& be = *sim.momentum()->implicitSolver();
    be.projectHessian(false);
    // Away from the predictor (the elastic part matters), along a random direction; the same in
    // both forms (same seed, same layout).
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    Values x = be.predictor(), d(x.size());
    for (double& xk : x) xk += u(rng);
    for (double& dk : d) dk = u(rng);
    const Values g = be.gradient(x), gp = be.gradient(axpy(h, d, x)), gm = be.gradient(axpy(-h, d, x));
    // E is a large sum: its difference quotient takes a longer step than the gradient's.
    const double hE = 1e-5;
    const double slope = dot(g, d), fd = (be.energy(axpy(hE, d, x)) - be.energy(axpy(-hE, d, x))) / (2 * hE);
    out.gradientError = std::max(out.gradientError, std::abs(fd - slope) / std::abs(slope));
    be.hessianAt(x);
    const Values Hd = be.hessianProduct(d);
    Values diff(Hd.size());
    for (std::size_t k = 0; k < Hd.size(); ++k) diff[k] = (gp[k] - gm[k]) / (2 * h) - Hd[k];
    out.hessianError = std::max(out.hessianError, norm(diff) / norm(Hd));
    products[form] = Hd;
    diagonals[form] = be.hessianDiagonal();
  }
  out.formsError = std::max(norm(axpy(-1.0, products[0], products[1])) / norm(products[0]),
                            norm(axpy(-1.0, diagonals[0], diagonals[1])) / norm(diagonals[0]));
  return out;
}

template <int D>
void checkAll() {
  for (const char* model : {"fixed_corotated", "neo_hookean", "stvk_hencky", "quartic", "unilateral_quartic"})
    for (int kernel : {2, 3}) {
      const Probe p = probe<D>(model, kernel);
      SCOPED_TRACE(std::string(model) + ", " + kernelName(kernel) + ", " + std::to_string(D) + "D");
      std::printf("%dD %-18s %-9s gradient %.2e  hessian %.2e  matrix-free vs assembled %.2e\n", D, model,
                  kernelName(kernel), p.gradientError, p.hessianError, p.formsError);
      EXPECT_LT(p.gradientError, 1e-6);
      EXPECT_LT(p.hessianError, 1e-6);
      EXPECT_LT(p.formsError, 1e-12);
    }
}

}  // namespace

TEST(ImplicitPotential, DerivativesMatchFiniteDifferences2D) { checkAll<2>(); }
TEST(ImplicitPotential, DerivativesMatchFiniteDifferences3D) { checkAll<3>(); }
