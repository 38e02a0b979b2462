// The implicit momentum solve (backward_euler.hpp). Over 500 lines for one reason: SNES's callbacks,
// the energy, its gradient, the Hessian (its product, diagonal blocks and assembly) and the walls'
// release all read one set of per-step arrays (SolverData), which stays private to this file so
// that PETSc's Vec and Mat never reach a header.
#include "mechanics/backward_euler.hpp"

#include "core/error.hpp"
#include "core/petsc_handle.hpp"
#include "material/energy_hessian.hpp"
#include "physics/grid_velocity.hpp"
#include "transfer/stencil.hpp"

#include <petscsnes.h>

#include <Eigen/StdVector>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace caldera {

using PetscVec = ::Vec;

template <int D>
struct SolverData {
  using Block = Mat<D>;
  template <class T> using Aligned = std::vector<T, Eigen::aligned_allocator<T>>;

  double dt = 0;
  // Unknowns: the owned nodes with mass, numbered first .. first + n - 1 (D components each).
  std::vector<int> dofOfNode;      // owned node -> local dof, -1 without mass
  std::vector<double> globalDof;   // local node (ghosts too) -> global dof, -1 without one
  std::vector<int> nodeOfDof;
  PetscInt n = 0, first = 0, N = 0;
  std::vector<double> mass;        // per dof
  Aligned<Vec<D>> vstar;           // per dof: p/m + dt g
  std::vector<unsigned char> fixed;  // per dof component
  // Per particle: V⁰, elasticity at its temperature, F_Eⁿ, and per stencil node s its local node
  // and g_s = F_Eⁿᵀ ∇Φ_s, so that F_E(v) = F_Eⁿ + dt Σ_s v_s g_sᵀ.
  int S = 0;
  std::size_t np = 0;
  std::vector<double> V0;
  std::vector<Elasticity> elasticity;
  Aligned<Mat<D>> F0;
  std::vector<int> node;
  Aligned<Vec<D>> g;
  Aligned<FMatrix<D>> H;           // projected ∂²ψ/∂F² at the last Hessian evaluation
  Aligned<Block> diagonal;         // per dof: the Hessian's D×D diagonal block
  std::vector<double> inverted;    // its inverse, for point-block Jacobi
  std::vector<double> velocity, force;  // per local node, D components
  double atol = 0;
  bool patterned = false;  // the assembled Hessian's nonzero pattern is this step's
  double forceScale = 0;    // |elastic impulses| at the solve's first gradient (round-off scale)
  bool forceScaled = false;
  bool project = true;     // PSD-project the per-particle blocks (off only to test the exact Hessian)

  Mat<D> deformation(std::size_t p, const std::vector<double>& v) const {
    Mat<D> F = F0[p];
    for (int s = 0; s < S; ++s) {
      const std::size_t k = p * S + s;
      F.noalias() += dt * Eigen::Map<const Vec<D>>(&v[static_cast<std::size_t>(node[k]) * D]) * g[k].transpose();
    }
    return F;
  }
};

template <int D>
class BackwardEulerSolver {
 public:
  BackwardEulerSolver(MPI_Comm comm, const Scene& scene, const BlockGrid<D>& grid, const MomentumFields<D>& fields,
                const ConstitutiveResponse<D>& response, StageTimers& timers);
  ~BackwardEulerSolver();
  BackwardEulerSolver(const BackwardEulerSolver&) = delete;
  BackwardEulerSolver& operator=(const BackwardEulerSolver&) = delete;

  // nodes: [m, m v] per owned node from P2G (without the stress impulse); on return [m, v^{n+1}].
  // Throws NewtonFailure (nodes untouched) when SNES does not converge. Collective.
  void solve(const Particles<D>& P, double dt, const Vec<D>& gravity, double* nodes);

  const NewtonReport& report() const { return report_; }
  void countRetry() { ++report_.retries; }
  SNES snes() const { return snes_; }

  // The pieces of the solve, public for the derivative tests. After prepare(), x holds the
  // predictor; energy, gradient and the Hessian product are those SNES sees.
  void prepare(const Particles<D>& P, double dt, const Vec<D>& gravity, const double* nodes);
  ::Vec unknowns() const { return x_; }
  double energy(::Vec x);
  void gradient(::Vec x, ::Vec g);
  void hessianAt(::Vec x);              // evaluates and keeps the projected per-particle blocks
  void applyHessian(::Vec in, ::Vec out) const;
  ::Mat hessian() const { return H_; }  // the matrix SNES solves with (a MATSHELL or assembled)
  void projectHessian(bool project);   // false: the exact Hessian, for the derivative tests

 private:
  using Impl = SolverData<D>;
  static PetscErrorCode objectiveCallback(SNES, ::Vec, PetscReal*, void*);
  static PetscErrorCode convergedCallback(SNES, PetscInt, PetscReal, PetscReal, PetscReal, SNESConvergedReason*, void*);
  static PetscErrorCode gradientCallback(SNES, ::Vec, ::Vec, void*);
  static PetscErrorCode hessianCallback(SNES, ::Vec, ::Mat, ::Mat, void*);
  static PetscErrorCode shellMult(::Mat, ::Vec, ::Vec);
  static PetscErrorCode shellDiagonal(::Mat, ::Vec);

  void createSnes();
  void number(const double* nodes);   // dofs of the owned nodes with mass; ghosts learn theirs
  void constrain(const double* nodes);
  void gatherParticles(const Particles<D>& P);
  void scatter(::Vec x, std::vector<double>& v) const;  // unknowns -> node velocities, ghosts too
  void assemble();
  void resizeObjects();
  void releaseWalls(::Vec x, double* nodes);

  MPI_Comm comm_;
  const Scene& scene_;
  const BlockGrid<D>& grid_;
  MomentumFields<D> fields_;
  const ConstitutiveResponse<D>& response_;
  StageTimers& timers_;
  std::unique_ptr<Impl> impl_;
  // Owned: a refused -momentum_ option throws from the constructor, which must leak nothing.
  SnesHandle snes_;
  VecHandle x_, r_;
  MatHandle H_;
  PetscInt sizedFor_ = -1;
  bool userAtol_ = false;
  NewtonReport report_;
};


namespace {

// Seconds PETSc logged for an event in the current stage.
double eventSeconds(const char* name) {
  PetscLogEvent id;
  CALDERA_PETSC(PetscLogEventGetId(name, &id));
  PetscEventPerfInfo info;
  CALDERA_PETSC(PetscLogEventGetPerfInfo(PETSC_DETERMINE, id, &info));
  return info.time;
}

}  // namespace

template <int D>
BackwardEulerSolver<D>::BackwardEulerSolver(MPI_Comm comm, const Scene& scene, const BlockGrid<D>& grid,
                                const MomentumFields<D>& fields, const ConstitutiveResponse<D>& response,
                                StageTimers& timers)
    : comm_(comm), scene_(scene), grid_(grid), fields_(fields), response_(response), timers_(timers),
      impl_(std::make_unique<Impl>()) {
  // The solve's cost split (Hessian products, preconditioner) comes from PETSc's event log.
  PetscBool logging = PETSC_FALSE;
  CALDERA_PETSC(PetscLogIsActive(&logging));
  if (!logging) CALDERA_PETSC(PetscLogDefaultBegin());
  createSnes();
}

// The SNES with Caldera's defaults, then the user's options. Made once; again per step with the
// assembled Hessian, whose multigrid levels (GAMG) cannot follow a new pattern after a reset.
template <int D>
void BackwardEulerSolver<D>::createSnes() {
  const Scene& scene = scene_;
  CALDERA_PETSC(SNESCreate(comm_, snes_.out()));  // destroys the one held before
  CALDERA_PETSC(SNESSetOptionsPrefix(snes_, "momentum_"));
  CALDERA_PETSC(SNESSetType(snes_, SNESNEWTONLS));
  // Converged when the gradient (a momentum residual) fell by 1e-4, or below 1e-8 of the momentum
  // the step moves (set per solve unless the user gives -momentum_snes_atol), or the Newton step is
  // below 1e-8 of the velocities: near the minimum the energy's change drowns in its round-off,
  // and the line search could not tell a better point from a worse one.
  CALDERA_PETSC(SNESSetTolerances(snes_, 0.0, 1e-4, 1e-8, 50, 10000));
  KSP ksp;
  PC pc;
  CALDERA_PETSC(SNESGetKSP(snes_, &ksp));
  CALDERA_PETSC(KSPSetType(ksp, KSPCG));
  // Inexact Newton: each direction to 1e-2 (the sand column's cost halved against 1e-6 or
  // Eisenstat-Walker, for the same deposit; docs/implicit.md).
  CALDERA_PETSC(KSPSetTolerances(ksp, 1e-2, PETSC_DEFAULT, PETSC_DEFAULT, 2000));
  CALDERA_PETSC(KSPGetPC(ksp, &pc));
  // Point-block Jacobi: each node's D×D block inverted, which couples a walled node's free and
  // fixed components correctly (on the elastic drop it needs as many CG iterations as Jacobi).
  CALDERA_PETSC(PCSetType(pc, PCPBJACOBI));
  CALDERA_PETSC(SNESSetObjective(snes_, objectiveCallback, this));
  CALDERA_PETSC(SNESSetFunction(snes_, nullptr, gradientCallback, this));
  CALDERA_PETSC(SNESSetConvergenceTest(snes_, convergedCallback, this, nullptr));
  CALDERA_PETSC_AS(InputError, SNESSetFromOptions(snes_));
  PetscBool given = PETSC_FALSE;
  CALDERA_PETSC(PetscOptionsHasName(nullptr, "momentum_", "-snes_atol", &given));
  userAtol_ = given;
  // Options are read once (SNESSetFromOptions above): a bad value is the user's input error.
  PCType type;
  CALDERA_PETSC(PCGetType(pc, &type));
  const std::string pcType = type ? type : "";
  if (scene.hessian == HessianForm::MatrixFree && pcType != PCJACOBI && pcType != PCPBJACOBI && pcType != PCNONE)
    throw InputError("-momentum_pc_type " + pcType + " needs the assembled Hessian (time.hessian: assembled); "
                     "the matrix-free one works with jacobi, pbjacobi or none");
}

template <int D>
BackwardEulerSolver<D>::~BackwardEulerSolver() = default;

template <int D>
void BackwardEulerSolver<D>::number(const double* nodes) {
  Impl& m = *impl_;
  constexpr int K = D + 1;
  const std::size_t owned = grid_.ownedNodes(), local = grid_.localNodes();
  m.dofOfNode.assign(owned, -1);
  m.nodeOfDof.clear();
  for (std::size_t j = 0; j < owned; ++j)
    if (nodes[j * K] > 0) {
      m.dofOfNode[j] = static_cast<int>(m.nodeOfDof.size());
      m.nodeOfDof.push_back(static_cast<int>(j));
    }
  m.n = static_cast<PetscInt>(m.nodeOfDof.size());
  CALDERA_MPI(MPI_Exscan(&m.n, &m.first, 1, MPIU_INT, MPI_SUM, comm_));
  int rank;
  CALDERA_MPI(MPI_Comm_rank(comm_, &rank));
  if (rank == 0) m.first = 0;
  CALDERA_MPI(MPI_Allreduce(&m.n, &m.N, 1, MPIU_INT, MPI_SUM, comm_));
  m.globalDof.assign(local, -1.0);
  for (PetscInt k = 0; k < m.n; ++k) m.globalDof[m.nodeOfDof[k]] = static_cast<double>(m.first + k);
  grid_.copyOwnersToGhosts(m.globalDof.data(), 1);
}

template <int D>
void BackwardEulerSolver<D>::constrain(const double* nodes) {
  // Which components the walls fix in the solve (module comment).
  Impl& m = *impl_;
  const auto& lat = grid_.lattice();
  const int NB = grid_.nodesPerBlock();
  m.fixed.assign(static_cast<std::size_t>(m.n) * D, 0);
  for (PetscInt k = 0; k < m.n; ++k) {
    const int j = m.nodeOfDof[k];
    const IVec<D> bc = BlockLattice<D>::coords(grid_.blockKey(j / NB));
    if (!nearWall<D>(lat, scene_.boundary_cells, bc)) continue;
    forEachWallAt<D>(lat, scene_, lat.node(bc, j % NB), [&](const WallSpec& wall, int a, const Vec<D>& normal) {
      unsigned char* f = &m.fixed[static_cast<std::size_t>(k) * D];
      if (wall.type == WallType::Sticky)
        std::fill(f, f + D, 1);
      else if (wall.type == WallType::Slip || m.vstar[k].dot(normal) < 0)
        f[a] = 1;
    });
  }
}

template <int D>
void BackwardEulerSolver<D>::gatherParticles(const Particles<D>& P) {
  Impl& m = *impl_;
  const Vec<D>* x = P.template as<Vec<D>>(P.x);
  const Mat<D>* F = P.template as<Mat<D>>(fields_.F);
  const double* V0 = P.data(P.volume0);
  const int* block = grid_.particleBlock().data();
  m.np = P.size();
  m.V0.assign(V0, V0 + m.np);
  m.elasticity.resize(m.np);
  m.F0.resize(m.np);
  withKernel(static_cast<int>(scene_.kernel), [&](auto kernel) {
    using Kernel = decltype(kernel);
    using St = Stencil<D, Kernel, true>;
    m.S = St::size;
    m.node.resize(m.np * St::size);
    m.g.resize(m.np * St::size);
    St st;
    for (std::size_t p = 0; p < m.np; ++p) {
      double stretch;
      response_.elasticAt(P, p, m.elasticity[p], stretch);
      m.F0[p] = stretch == 1 ? F[p] : Mat<D>(F[p] / stretch);
      st.compute(grid_, x[p], block[p]);
      for (int s = 0; s < St::size; ++s) {
        m.node[p * St::size + s] = st.node[s];
        m.g[p * St::size + s] = m.F0[p].transpose() * st.gradient[s];
      }
    }
  });
}

template <int D>
void BackwardEulerSolver<D>::scatter(::Vec x, std::vector<double>& v) const {
  const Impl& m = *impl_;
  v.assign(grid_.localNodes() * D, 0.0);
  const PetscScalar* a;
  CALDERA_PETSC(VecGetArrayRead(x, &a));
  for (PetscInt k = 0; k < m.n; ++k)
    for (int c = 0; c < D; ++c) v[static_cast<std::size_t>(m.nodeOfDof[k]) * D + c] = a[k * D + c];
  CALDERA_PETSC(VecRestoreArrayRead(x, &a));
  grid_.copyOwnersToGhosts(v.data(), D);
}

template <int D>
void BackwardEulerSolver<D>::prepare(const Particles<D>& P, double dt, const Vec<D>& gravity, const double* nodes) {
  Impl& m = *impl_;
  constexpr int K = D + 1;
  m.dt = dt;
  number(nodes);
  m.mass.resize(m.n);
  m.vstar.resize(m.n);
  double scale = 0;  // |Σ m (|v*| + |g| dt)|: the momentum the step moves, for the absolute tolerance
  for (PetscInt k = 0; k < m.n; ++k) {
    const double* nd = nodes + static_cast<std::size_t>(m.nodeOfDof[k]) * K;
    m.mass[k] = nd[0];
    m.vstar[k] = Eigen::Map<const Vec<D>>(nd + 1) / nd[0] + dt * gravity;
    const double s = nd[0] * (m.vstar[k].norm() + gravity.norm() * dt);
    scale += s * s;
  }
  CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &scale, 1, MPI_DOUBLE, MPI_SUM, comm_));
  m.atol = 1e-8 * std::sqrt(scale);
  constrain(nodes);
  gatherParticles(P);
  m.patterned = false;
  m.forceScale = 0;
  m.forceScaled = false;
  resizeObjects();
  PetscScalar* a;
  CALDERA_PETSC(VecGetArray(x_, &a));
  for (PetscInt k = 0; k < m.n; ++k)
    for (int c = 0; c < D; ++c) a[k * D + c] = m.fixed[k * D + c] ? 0.0 : m.vstar[k][c];
  CALDERA_PETSC(VecRestoreArray(x_, &a));
}

template <int D>
void BackwardEulerSolver<D>::resizeObjects() {
  const Impl& m = *impl_;
  const bool assembled = scene_.hessian == HessianForm::Assembled;
  // Any rank's new size means new (collective) objects on every rank.
  int resized = sizedFor_ != m.n * D, anyResized = 0;
  CALDERA_MPI(MPI_Allreduce(&resized, &anyResized, 1, MPI_INT, MPI_MAX, comm_));
  if (!anyResized && !assembled) return;  // an assembled pattern follows the particles
  if (assembled) createSnes();
  if (anyResized || assembled) {
    CALDERA_PETSC(SNESReset(snes_));  // work vectors of the old size
    r_.reset();
    CALDERA_PETSC(VecCreateMPI(comm_, m.n * D, m.N * D, x_.out()));
    CALDERA_PETSC(VecSetBlockSize(x_, D));
    CALDERA_PETSC(VecDuplicate(x_, r_.out()));
  }
  H_.reset();
  if (assembled) {
    CALDERA_PETSC(MatCreate(comm_, H_.out()));
    CALDERA_PETSC(MatSetSizes(H_, m.n * D, m.n * D, m.N * D, m.N * D));
    CALDERA_PETSC(MatSetBlockSize(H_, D));
    CALDERA_PETSC(MatSetType(H_, MATAIJ));
    // The rigid-body modes of the nodes, for algebraic multigrid (GAMG's near-null space).
    PetscVec coordinates;
    CALDERA_PETSC(VecCreateMPI(comm_, m.n * D, m.N * D, &coordinates));
    CALDERA_PETSC(VecSetBlockSize(coordinates, D));
    PetscScalar* c;
    CALDERA_PETSC(VecGetArray(coordinates, &c));
    for (PetscInt k = 0; k < m.n; ++k) Eigen::Map<Vec<D>>(c + k * D) = grid_.nodePosition(m.nodeOfDof[k]);
    CALDERA_PETSC(VecRestoreArray(coordinates, &c));
    MatNullSpace rigid;
    CALDERA_PETSC(MatNullSpaceCreateRigidBody(coordinates, &rigid));
    CALDERA_PETSC(MatSetNearNullSpace(H_, rigid));
    CALDERA_PETSC(MatNullSpaceDestroy(&rigid));
    CALDERA_PETSC(VecDestroy(&coordinates));
  } else {
    CALDERA_PETSC(MatCreateShell(comm_, m.n * D, m.n * D, m.N * D, m.N * D, this, H_.out()));
    CALDERA_PETSC(MatSetBlockSize(H_, D));
    CALDERA_PETSC(MatShellSetOperation(H_, MATOP_MULT, reinterpret_cast<void (*)(void)>(shellMult)));
    CALDERA_PETSC(MatShellSetOperation(H_, MATOP_GET_DIAGONAL, reinterpret_cast<void (*)(void)>(shellDiagonal)));
    CALDERA_PETSC(MatShellSetOperation(H_, MATOP_INVERT_BLOCK_DIAGONAL,
                                       reinterpret_cast<void (*)(void)>(+[](::Mat A, const PetscScalar** values) -> PetscErrorCode {
                                         BackwardEulerSolver* self;
                                         PetscCall(MatShellGetContext(A, &self));
                                         *values = self->impl_->inverted.data();
                                         return 0;
                                       })));
  }
  CALDERA_PETSC(MatSetOption(H_, MAT_SPD, PETSC_TRUE));
  CALDERA_PETSC(SNESSetObjective(snes_, objectiveCallback, this));
  CALDERA_PETSC(SNESSetFunction(snes_, r_, gradientCallback, this));
  CALDERA_PETSC(SNESSetJacobian(snes_, H_, H_, hessianCallback, this));
  sizedFor_ = m.n * D;
}

template <int D>
double BackwardEulerSolver<D>::energy(::Vec x) {
  Impl& m = *impl_;
  scatter(x, m.velocity);
  double local = 0;
  for (PetscInt k = 0; k < m.n; ++k)
    local += 0.5 * m.mass[k] * (Eigen::Map<const Vec<D>>(&m.velocity[m.nodeOfDof[k] * D]) - m.vstar[k]).squaredNorm();
  for (std::size_t p = 0; p < m.np; ++p) local += m.V0[p] * energyDensity<D>(m.elasticity[p], m.deformation(p, m.velocity));
  double global = 0;
  CALDERA_MPI(MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, comm_));
  return global;
}

template <int D>
void BackwardEulerSolver<D>::gradient(::Vec x, ::Vec out) {
  Impl& m = *impl_;
  scatter(x, m.velocity);
  m.force.assign(grid_.localNodes() * D, 0.0);
  for (std::size_t p = 0; p < m.np; ++p) {
    const Mat<D> P = firstPiola<D>(m.elasticity[p], m.deformation(p, m.velocity));
    const double w = m.dt * m.V0[p];
    for (int s = 0; s < m.S; ++s) {
      const std::size_t k = p * m.S + s;
      const Vec<D> f = w * (P * m.g[k]);
      Eigen::Map<Vec<D>>(&m.force[static_cast<std::size_t>(m.node[k]) * D]) += f;
      if (!m.forceScaled) m.forceScale += f.squaredNorm();
    }
  }
  if (!m.forceScaled) {  // the first evaluation of a solve: the size of the elastic impulses
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &m.forceScale, 1, MPI_DOUBLE, MPI_SUM, comm_));
    m.forceScale = std::sqrt(m.forceScale);
    m.forceScaled = true;
  }
  grid_.sumGhostsToOwners(m.force.data(), D);
  PetscScalar* a;
  CALDERA_PETSC(VecGetArray(out, &a));
  for (PetscInt k = 0; k < m.n; ++k) {
    const std::size_t j = static_cast<std::size_t>(m.nodeOfDof[k]) * D;
    for (int c = 0; c < D; ++c)
      a[k * D + c] = m.mass[k] * (m.velocity[j + c] - m.vstar[k][c]) + m.force[j + c];
  }
  CALDERA_PETSC(VecRestoreArray(out, &a));
}

template <int D>
void BackwardEulerSolver<D>::hessianAt(::Vec x) {
  Impl& m = *impl_;
  scatter(x, m.velocity);
  m.H.resize(m.np);
  for (std::size_t p = 0; p < m.np; ++p) m.H[p] = energyDerivatives<D>(m.elasticity[p], m.deformation(p, m.velocity), m.project).H;
  // The diagonal blocks dt² V⁰ Σ_ce H_(ac)(be) g_c g_e + m I, fixed components decoupled.
  std::vector<double> blocks(grid_.localNodes() * D * D, 0.0);
  for (std::size_t p = 0; p < m.np; ++p) {
    const double w = m.dt * m.dt * m.V0[p];
    for (int s = 0; s < m.S; ++s) {
      const std::size_t k = p * m.S + s;
      const Mat<D> gg = m.g[k] * m.g[k].transpose();
      Mat<D> Kss = Mat<D>::Zero();
      for (int c = 0; c < D; ++c)
        for (int e = 0; e < D; ++e) Kss += gg(c, e) * m.H[p].template block<D, D>(D * c, D * e);
      Eigen::Map<Mat<D>>(&blocks[static_cast<std::size_t>(m.node[k]) * D * D]) += w * Kss;
    }
  }
  grid_.sumGhostsToOwners(blocks.data(), D * D);
  m.diagonal.resize(m.n);
  m.inverted.resize(static_cast<std::size_t>(m.n) * D * D);
  for (PetscInt k = 0; k < m.n; ++k) {
    Mat<D> B = Eigen::Map<const Mat<D>>(&blocks[static_cast<std::size_t>(m.nodeOfDof[k]) * D * D]);
    B.diagonal().array() += m.mass[k];
    for (int c = 0; c < D; ++c)
      if (m.fixed[k * D + c]) {
        B.row(c).setZero();
        B.col(c).setZero();
        B(c, c) = 1;
      }
    m.diagonal[k] = B;
    Eigen::Map<Mat<D>>(&m.inverted[static_cast<std::size_t>(k) * D * D]) = B.inverse();
  }
  if (scene_.hessian == HessianForm::Assembled) assemble();
}

template <int D>
void BackwardEulerSolver<D>::projectHessian(bool project) {
  impl_->project = project;
}

template <int D>
void BackwardEulerSolver<D>::applyHessian(::Vec in, ::Vec out) const {
  Impl& m = *impl_;
  // Fixed components: identity rows and columns.
  std::vector<double>& v = m.velocity;  // scratch: energy and gradient scatter their own
  v.assign(grid_.localNodes() * D, 0.0);
  const PetscScalar* a;
  CALDERA_PETSC(VecGetArrayRead(in, &a));
  for (PetscInt k = 0; k < m.n; ++k)
    for (int c = 0; c < D; ++c)
      v[static_cast<std::size_t>(m.nodeOfDof[k]) * D + c] = m.fixed[k * D + c] ? 0.0 : a[k * D + c];
  grid_.copyOwnersToGhosts(v.data(), D);
  std::vector<double>& y = m.force;
  y.assign(grid_.localNodes() * D, 0.0);
  for (std::size_t p = 0; p < m.np; ++p) {
    Mat<D> dF = Mat<D>::Zero();
    for (int s = 0; s < m.S; ++s) {
      const std::size_t k = p * m.S + s;
      dF.noalias() += Eigen::Map<const Vec<D>>(&v[static_cast<std::size_t>(m.node[k]) * D]) * m.g[k].transpose();
    }
    const Mat<D> dP = (m.dt * m.dt * m.V0[p]) * caldera::hessianProduct<D>(m.H[p], dF);
    for (int s = 0; s < m.S; ++s) {
      const std::size_t k = p * m.S + s;
      Eigen::Map<Vec<D>>(&y[static_cast<std::size_t>(m.node[k]) * D]) += dP * m.g[k];
    }
  }
  grid_.sumGhostsToOwners(y.data(), D);
  PetscScalar* b;
  CALDERA_PETSC(VecGetArray(out, &b));
  for (PetscInt k = 0; k < m.n; ++k) {
    const std::size_t j = static_cast<std::size_t>(m.nodeOfDof[k]) * D;
    for (int c = 0; c < D; ++c)
      b[k * D + c] = m.fixed[k * D + c] ? a[k * D + c] : m.mass[k] * a[k * D + c] + y[j + c];
  }
  CALDERA_PETSC(VecRestoreArray(out, &b));
  CALDERA_PETSC(VecRestoreArrayRead(in, &a));
}

template <int D>
void BackwardEulerSolver<D>::assemble() {
  // H = M + Σ_p dt² V⁰ K_p, with K_p's block (s, t) = Σ_ce H_(ac)(be) g_s,c g_t,e; the pattern from a
  // first pass into a preallocator (it follows the particles, so it is found again every step).
  Impl& m = *impl_;
  auto insert = [&](::Mat A, bool values) {
    std::vector<PetscInt> rows(m.S);
    std::vector<int> which(m.S);
    std::vector<double> block(static_cast<std::size_t>(m.S) * m.S * D * D, 0.0);
    Eigen::Matrix<double, D * D, D> Hg[64];
    for (std::size_t p = 0; p < m.np; ++p) {
      int used = 0;
      for (int s = 0; s < m.S; ++s) {
        const double gid = m.globalDof[m.node[p * m.S + s]];
        if (gid >= 0) {
          rows[used] = static_cast<PetscInt>(gid);
          which[used++] = s;
        }
      }
      if (values) {
        const double w = m.dt * m.dt * m.V0[p];
        for (int t = 0; t < used; ++t) {  // Hg_t(:, b) = H vec(e_b g_tᵀ)
          const Vec<D>& gt = m.g[p * m.S + which[t]];
          Hg[t].setZero();
          for (int b = 0; b < D; ++b)
            for (int e = 0; e < D; ++e) Hg[t].col(b) += gt[e] * m.H[p].col(b + D * e);
        }
        // Row-major blocks of (used·D)², PETSc's default orientation for MatSetValuesBlocked.
        for (int s = 0; s < used; ++s) {
          const Vec<D>& gs = m.g[p * m.S + which[s]];
          for (int t = 0; t < used; ++t)
            for (int a = 0; a < D; ++a)
              for (int b = 0; b < D; ++b) {
                double sum = 0;
                for (int c = 0; c < D; ++c) sum += gs[c] * Hg[t](a + D * c, b);
                block[(static_cast<std::size_t>(s) * D + a) * used * D + t * D + b] = w * sum;
              }
        }
      }
      CALDERA_PETSC(MatSetValuesBlocked(A, used, rows.data(), used, rows.data(), block.data(), ADD_VALUES));
    }
    for (PetscInt k = 0; k < m.n; ++k) {  // the mass (and the pattern's diagonal)
      const PetscInt row = m.first + k;
      Mat<D> Mk = Mat<D>::Zero();
      if (values) Mk.diagonal().setConstant(m.mass[k]);
      CALDERA_PETSC(MatSetValuesBlocked(A, 1, &row, 1, &row, Mk.data(), ADD_VALUES));
    }
    CALDERA_PETSC(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
    CALDERA_PETSC(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  };
  if (!m.patterned) {  // once per step: the Newton iterations of a solve share the stencils
    ::Mat pre;
    CALDERA_PETSC(MatCreate(comm_, &pre));
    CALDERA_PETSC(MatSetSizes(pre, m.n * D, m.n * D, m.N * D, m.N * D));
    CALDERA_PETSC(MatSetBlockSize(pre, D));
    CALDERA_PETSC(MatSetType(pre, MATPREALLOCATOR));
    CALDERA_PETSC(MatSetUp(pre));
    insert(pre, false);
    CALDERA_PETSC(MatPreallocatorPreallocate(pre, PETSC_TRUE, H_));
    CALDERA_PETSC(MatSetOption(H_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
    CALDERA_PETSC(MatDestroy(&pre));
    m.patterned = true;
  }
  CALDERA_PETSC(MatZeroEntries(H_));
  insert(H_, true);
  std::vector<PetscInt> rows;
  for (PetscInt k = 0; k < m.n; ++k)
    for (int c = 0; c < D; ++c)
      if (m.fixed[k * D + c]) rows.push_back((m.first + k) * D + c);
  CALDERA_PETSC(MatZeroRowsColumns(H_, static_cast<PetscInt>(rows.size()), rows.data(), 1.0, nullptr, nullptr));
}

template <int D>
PetscErrorCode BackwardEulerSolver<D>::convergedCallback(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm,
                                                         PetscReal fnorm, SNESConvergedReason* reason, void* ctx) {
  PetscCall(SNESConvergedDefault(snes, it, xnorm, snorm, fnorm, reason, nullptr));
  // A gradient at the round-off of the elastic impulses (a body at rest, or one that needs no
  // stress at all: then both are 0) is converged; the line search could not improve on it.
  const Impl& m = *static_cast<BackwardEulerSolver*>(ctx)->impl_;
  if (*reason == SNES_CONVERGED_ITERATING && fnorm <= 1e-12 * m.forceScale) *reason = SNES_CONVERGED_FNORM_ABS;
  return 0;
}

template <int D>
PetscErrorCode BackwardEulerSolver<D>::objectiveCallback(SNES, ::Vec x, PetscReal* f, void* ctx) {
  try {
    *f = static_cast<BackwardEulerSolver*>(ctx)->energy(x);
  } catch (const std::exception& e) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
  }
  return 0;
}

template <int D>
PetscErrorCode BackwardEulerSolver<D>::gradientCallback(SNES, ::Vec x, ::Vec g, void* ctx) {
  try {
    BackwardEulerSolver& self = *static_cast<BackwardEulerSolver*>(ctx);
    self.gradient(x, g);
    // Fixed components take no part in the solve.
    const Impl& m = *self.impl_;
    PetscScalar* a;
    PetscCall(VecGetArray(g, &a));
    for (PetscInt k = 0; k < m.n * D; ++k)
      if (m.fixed[k]) a[k] = 0;
    PetscCall(VecRestoreArray(g, &a));
  } catch (const std::exception& e) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
  }
  return 0;
}

template <int D>
PetscErrorCode BackwardEulerSolver<D>::hessianCallback(SNES, ::Vec x, ::Mat, ::Mat, void* ctx) {
  try {
    BackwardEulerSolver& self = *static_cast<BackwardEulerSolver*>(ctx);
    self.hessianAt(x);
    // A new state of the matrix (a shell's too): the preconditioner is set up again for it.
    PetscCall(MatAssemblyBegin(self.H_, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(self.H_, MAT_FINAL_ASSEMBLY));
  } catch (const std::exception& e) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
  }
  return 0;
}

template <int D>
PetscErrorCode BackwardEulerSolver<D>::shellMult(::Mat A, ::Vec in, ::Vec out) {
  BackwardEulerSolver* self;
  PetscCall(MatShellGetContext(A, &self));
  try {
    self->applyHessian(in, out);
  } catch (const std::exception& e) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
  }
  return 0;
}

template <int D>
PetscErrorCode BackwardEulerSolver<D>::shellDiagonal(::Mat A, ::Vec d) {
  BackwardEulerSolver* self;
  PetscCall(MatShellGetContext(A, &self));
  const Impl& m = *self->impl_;
  PetscScalar* a;
  PetscCall(VecGetArray(d, &a));
  for (PetscInt k = 0; k < m.n; ++k)
    for (int c = 0; c < D; ++c) a[k * D + c] = m.diagonal[k](c, c);
  PetscCall(VecRestoreArray(d, &a));
  return 0;
}

template <int D>
void BackwardEulerSolver<D>::releaseWalls(::Vec x, double* nodes) {
  // v on every owned node; a walled one gets the wall condition applied to v − r/m on its fixed
  // components, r the unconstrained gradient at the solution (module comment).
  Impl& m = *impl_;
  constexpr int K = D + 1;
  gradient(x, r_);
  const auto& lat = grid_.lattice();
  const int NB = grid_.nodesPerBlock();
  const PetscScalar *v, *r;
  CALDERA_PETSC(VecGetArrayRead(x, &v));
  CALDERA_PETSC(VecGetArrayRead(r_, &r));
  for (std::size_t j = 0; j < grid_.ownedNodes(); ++j)
    if (m.dofOfNode[j] < 0) Eigen::Map<Vec<D>>(nodes + j * K + 1).setZero();
  for (PetscInt k = 0; k < m.n; ++k) {
    const int j = m.nodeOfDof[k];
    Eigen::Map<Vec<D>> out(nodes + static_cast<std::size_t>(j) * K + 1);
    bool walled = false;
    for (int c = 0; c < D; ++c) {
      out[c] = v[k * D + c];
      if (m.fixed[k * D + c]) {
        out[c] -= r[k * D + c] / m.mass[k];
        walled = true;
      }
    }
    if (!walled) continue;
    const IVec<D> bc = BlockLattice<D>::coords(grid_.blockKey(j / NB));
    forEachWallAt<D>(lat, scene_, lat.node(bc, j % NB),
                     [&](const WallSpec& wall, int, const Vec<D>& normal) { applyWall<D>(wall, normal, out); });
  }
  CALDERA_PETSC(VecRestoreArrayRead(x, &v));
  CALDERA_PETSC(VecRestoreArrayRead(r_, &r));
}

template <int D>
void BackwardEulerSolver<D>::solve(const Particles<D>& P, double dt, const Vec<D>& gravity, double* nodes) {
  auto t = timers_.scope(Stage::Newton);
  const double hessianBefore = eventSeconds("MatMult") + eventSeconds("SNESJacobianEval");
  const double pcBefore = eventSeconds("PCSetUp") + eventSeconds("PCApply");
  prepare(P, dt, gravity, nodes);
  if (!userAtol_) {
    PetscReal atol, rtol, stol;
    PetscInt maxit, maxf;
    CALDERA_PETSC(SNESGetTolerances(snes_, &atol, &rtol, &stol, &maxit, &maxf));
    CALDERA_PETSC(SNESSetTolerances(snes_, impl_->atol, rtol, stol, maxit, maxf));
  }
  CALDERA_PETSC_AS(NumericalError, SNESSolve(snes_, nullptr, x_));
  SNESConvergedReason reason;
  PetscInt its, lits;
  CALDERA_PETSC(SNESGetConvergedReason(snes_, &reason));
  CALDERA_PETSC(SNESGetIterationNumber(snes_, &its));
  CALDERA_PETSC(SNESGetLinearSolveIterations(snes_, &lits));
  timers_.countWithin(Stage::Hessian, Stage::Newton,
                      eventSeconds("MatMult") + eventSeconds("SNESJacobianEval") - hessianBefore);
  timers_.countWithin(Stage::Preconditioner, Stage::Newton, eventSeconds("PCSetUp") + eventSeconds("PCApply") - pcBefore);
  report_.newton += its;
  report_.krylov += lits;
  if (reason < 0) {
    std::ostringstream os;
    os << "the implicit momentum solve did not converge at dt = " << dt << ": SNES " << SNESConvergedReasons[reason]
       << " after " << its << " Newton and " << lits << " Krylov iterations";
    throw NewtonFailure(os.str());
  }
  ++report_.solves;
  releaseWalls(x_, nodes);
}



// The facade: PETSc's types stay out of the header (its Vec and Mat would clash with Caldera's).
template <int D>
BackwardEuler<D>::BackwardEuler(MPI_Comm comm, const Scene& scene, const BlockGrid<D>& grid,
                                const MomentumFields<D>& fields, const ConstitutiveResponse<D>& response,
                                StageTimers& timers)
    : solver_(std::make_unique<BackwardEulerSolver<D>>(comm, scene, grid, fields, response, timers)) {}

template <int D>
BackwardEuler<D>::~BackwardEuler() = default;

template <int D>
void BackwardEuler<D>::solve(const Particles<D>& P, double dt, const Vec<D>& gravity, double* nodes) {
  solver_->solve(P, dt, gravity, nodes);
}
template <int D>
const NewtonReport& BackwardEuler<D>::report() const {
  return solver_->report();
}
template <int D>
void BackwardEuler<D>::countRetry() {
  solver_->countRetry();
}
template <int D>
void BackwardEuler<D>::prepare(const Particles<D>& P, double dt, const Vec<D>& gravity, const double* nodes) {
  solver_->prepare(P, dt, gravity, nodes);
}
template <int D>
void BackwardEuler<D>::projectHessian(bool project) {
  solver_->projectHessian(project);
}

namespace {

// A PETSc vector of the unknowns' layout holding v, and back.
PetscVec vectorOf(PetscVec layout, const std::vector<double>& v) {
  PetscVec x;
  CALDERA_PETSC(VecDuplicate(layout, &x));
  PetscScalar* a;
  CALDERA_PETSC(VecGetArray(x, &a));
  std::copy(v.begin(), v.end(), a);
  CALDERA_PETSC(VecRestoreArray(x, &a));
  return x;
}
std::vector<double> valuesOf(PetscVec x) {
  PetscInt n;
  const PetscScalar* a;
  CALDERA_PETSC(VecGetLocalSize(x, &n));
  CALDERA_PETSC(VecGetArrayRead(x, &a));
  std::vector<double> v(a, a + n);
  CALDERA_PETSC(VecRestoreArrayRead(x, &a));
  return v;
}

}  // namespace

template <int D>
std::vector<double> BackwardEuler<D>::predictor() const {
  return valuesOf(solver_->unknowns());
}
template <int D>
double BackwardEuler<D>::energy(const std::vector<double>& v) {
  PetscVec x = vectorOf(solver_->unknowns(), v);
  const double e = solver_->energy(x);
  CALDERA_PETSC(VecDestroy(&x));
  return e;
}
template <int D>
std::vector<double> BackwardEuler<D>::gradient(const std::vector<double>& v) {
  PetscVec x = vectorOf(solver_->unknowns(), v), g;
  CALDERA_PETSC(VecDuplicate(x, &g));
  solver_->gradient(x, g);
  std::vector<double> out = valuesOf(g);
  CALDERA_PETSC(VecDestroy(&x));
  CALDERA_PETSC(VecDestroy(&g));
  return out;
}
template <int D>
void BackwardEuler<D>::hessianAt(const std::vector<double>& v) {
  PetscVec x = vectorOf(solver_->unknowns(), v);
  solver_->hessianAt(x);
  CALDERA_PETSC(VecDestroy(&x));
}
template <int D>
std::vector<double> BackwardEuler<D>::hessianProduct(const std::vector<double>& d) {
  PetscVec x = vectorOf(solver_->unknowns(), d), y;
  CALDERA_PETSC(VecDuplicate(x, &y));
  CALDERA_PETSC(MatMult(solver_->hessian(), x, y));
  std::vector<double> out = valuesOf(y);
  CALDERA_PETSC(VecDestroy(&x));
  CALDERA_PETSC(VecDestroy(&y));
  return out;
}

template <int D>
std::vector<double> BackwardEuler<D>::hessianDiagonal() {
  PetscVec d;
  CALDERA_PETSC(VecDuplicate(solver_->unknowns(), &d));
  CALDERA_PETSC(MatGetDiagonal(solver_->hessian(), d));
  std::vector<double> out = valuesOf(d);
  CALDERA_PETSC(VecDestroy(&d));
  return out;
}

template class BackwardEuler<2>;
template class BackwardEuler<3>;

}  // namespace caldera
