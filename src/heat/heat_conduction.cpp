// Implicit heat conduction (spec section 1). See heat_conduction.hpp and docs/heat.md.
//
// Per geometry (first call, or whenever particles moved):
//   P2G of [M_i, fixed mass, fixed mass * theta, H_ii, heat input] -> halo sum -> node state
//   (inactive / free / prescribed) -> global numbering of the free nodes -> H per node pair ->
//   MPIAIJ by COO (or the MATSHELL) -> lifting H_FD theta_D of the prescribed nodes.
// Per step: P2G of energy -> theta_i^n -> right-hand side -> KSP solve -> G2P (PIC/FLIP/blend).
#include "heat/heat_conduction.hpp"

#include "heat/bdf2.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"
#include "heat/heat_coefficients.hpp"
#include "heat/heat_operator.hpp"
#include "heat/heat_stencil.hpp"
#include "heat/heat_stiffness.hpp"
#include "heat/heat_transfer.hpp"
#include "heat/temperature_limiter.hpp"
#include "transfer/stencil.hpp"

#include <petscksp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace caldera {
namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <int D>
Vec<D> toVec(const Vector& v) {
  Vec<D> r = Vec<D>::Zero();
  for (int a = 0; a < D && a < static_cast<int>(v.size()); ++a) r[a] = v[a];
  return r;
}

template <int D>
bool insideBox(const Vec<D>& x, const Vector& lo, const Vector& hi) {
  for (int a = 0; a < D; ++a)
    if (x[a] < lo[a] || x[a] > hi[a]) return false;
  return true;
}

}  // namespace

template <int D>
struct HeatConduction<D>::Impl {
  MPI_Comm comm;
  int rank = 0, ranks = 1;
  HeatSetup setup;
  Particles<D>& P;
  FieldId T, Tprev = -1;
  FieldId F = -1;          // the deformation gradient, when mechanics deforms the body
  FieldId gradT = -1;      // grad theta_p, carried only with heat.transfer = affine
  int order = 1;           // heat.kernel's B-spline order
  int gridWidth = 3;       // the stencil width the grid was activated for (setup.gridKernel)
  double flipWeight = 1;   // 1 = FLIP, 0 = PIC (affine: flip_blend)
  HeatIntegrator integrator = HeatIntegrator::BackwardEuler;
  // kappa(theta), c(theta) per material, taken at theta_p at the start of each step (lagged).
  std::vector<HeatCoefficients> coefficients;
  bool kappaVaries = false, cVaries = false;  // some material has that table
  HeatOperator mode = HeatOperator::Auto;
  bool matrixFree = false;  // the operator of the current geometry
  bool shellIsA = false;    // A is the MATSHELL
  // heat.operator = auto: each solve that builds its operator takes the one predicted cheaper from
  // the running measurement (operator_choice.hpp). A grid that does not change keeps the operator
  // it was built with (assembled, no shell can beat a reused matrix and preconditioner).
  OperatorChoice chooser;
  double operatorSeconds = 0;  // this step's build of the operator and its values
  long solvesWith[2] = {0, 0};  // solves of this run with the assembled operator, the shell

  // What the current geometry was built for.
  const BlockGrid<D>* grid = nullptr;
  std::size_t L = 0, O = 0, np = 0;
  bool haveGeometry = false;

  // Per particle (geometry): m_p c_p, kappa_p V_p, fixed region temperature (NaN if none), the
  // local block of the heat stencil's base node.
  std::vector<double> mc, kv, fixedT;
  std::vector<int> hblock;
  // Per local node.
  std::vector<double> M, Hdiag, source, prescribed, gid;
  std::vector<int> state;
  std::vector<double> theta, thetaNew, work, work2;  // node temperatures and scratch
  std::vector<double> lift;                           // (H_FD theta_D) on owned nodes
  bool hasPrescribed = false;
  // Unknowns: owned free nodes, numbered first .. first + nLocal - 1.
  std::vector<PetscInt> freeOwned;
  PetscInt nLocal = 0, nGlobal = 0, first = 0;

  // Assembled operator: COO entries [H pairs..., mass diagonal of owned free rows].
  std::vector<PetscInt> cooI, cooJ;
  std::vector<PetscScalar> hval, cooVal;
  std::size_t nH = 0;

  ::Mat A = nullptr;
  ::Vec x = nullptr, b = nullptr;
  KSP ksp = nullptr;
  double coefM = -1, coefH = -1, matDt = -1;  // what A currently holds: coefM M/dt + coefH H
  std::vector<PetscReal> history;

  // Time history for BDF2: the last nodal increment theta^{n+1} - theta^n on an unchanged grid.
  std::vector<double> increment;
  bool incrementValid = false;
  // FLIP on an unchanged grid keeps the nodal state: theta^n = last theta^{n+1} + P2G of what
  // other effects did to theta_p since our G2P (re-projecting through P2G(G2P(.)) each step would
  // smooth the state and cost the second-order integrators their order).
  std::vector<double> nodalState, particleLast;
  bool stateValid = false;
  bool haveHistory = false;
  double lastDt = 0;
  HeatHistory restored;  // from a checkpoint, until the first step has (re)built the geometry
  bool pendingRestore = false;

  Impl(MPI_Comm c, const HeatSetup& s, Particles<D>& p, FieldId t, FieldId f) : comm(c), setup(s), P(p), T(t), F(f) {
    CALDERA_MPI(MPI_Comm_rank(comm, &rank));
    CALDERA_MPI(MPI_Comm_size(comm, &ranks));
    order = static_cast<int>(setup.heat.kernel);
    gridWidth = static_cast<int>(setup.gridKernel) + 1;
    if (order > static_cast<int>(setup.gridKernel))
      throw InputError("heat.kernel must not be wider than kernel: the grid is activated for kernel's stencil");
    const auto& h = setup.heat;
    integrator = h.integrator;
    for (const auto& m : setup.materials) {
      coefficients.emplace_back(m);
      kappaVaries |= coefficients.back().conductivityVaries();
      cVaries |= coefficients.back().specificHeatVaries();
    }
    // BDF2's history term M (theta^n - theta^{n-1}) does not conserve sum m e(theta) when M changes
    // with c(theta) each step; the scene rejects the pair (exit 2), this is the library's guard.
    if (cVaries && integrator == HeatIntegrator::BDF2)
      throw InputError("heat.integrator bdf2 does not support a specific_heat table; use backward_euler or crank_nicolson");
    // pic: 0; flip: 1; blend: flip_blend; affine: flip_blend (1, the default: affine FLIP; 0: APIC)
    flipWeight = h.transfer == HeatTransfer::Pic ? 0 : h.transfer == HeatTransfer::Flip ? 1 : h.flip_blend;
    // The affine transfer's particle gradient exists only when it is used (effects cost nothing).
    // Step 0 estimates it (estimateAffineGradients); a restarted run finds it in the checkpoint.
    if (h.transfer == HeatTransfer::Affine) gradT = P.add("temperature_gradient", D, FieldKind::Real, "K/m");
    mode = h.operator_type;
    matrixFree = mode == HeatOperator::MatrixFree;
    // BDF2 needs theta_p^{n-1}; as a particle field it migrates and is checkpointed with the rest.
    if (integrator == HeatIntegrator::BDF2) Tprev = P.add("temperature_previous", 1, FieldKind::Real, "K");

    CALDERA_PETSC(KSPCreate(comm, &ksp));
    CALDERA_PETSC(KSPSetOptionsPrefix(ksp, "heat_"));
    CALDERA_PETSC(KSPSetType(ksp, KSPCG));
    PC pc;
    CALDERA_PETSC(KSPGetPC(ksp, &pc));
    CALDERA_PETSC(PCSetType(pc, PCJACOBI));
    // 1e-10 relative to ||b|| in the true residual norm: the energy error of a step is
    // dt * sum(r) <= rtol * ~E, so 100 insulated steps conserve energy to ~1e-8 relative.
    // No divergence test: CG on an SPD system does not diverge, and with theta^n as first guess
    // at a huge dt the initial residual legitimately exceeds ||b|| = ||M theta / dt|| by far.
    CALDERA_PETSC(KSPSetTolerances(ksp, 1e-10, 1e-50, 1e300, 10000));
    CALDERA_PETSC(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED));
    CALDERA_PETSC(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE));  // theta^n is a good first guess
    CALDERA_PETSC_AS(InputError, KSPSetFromOptions(ksp));  // the user's -heat_ options
    PetscInt maxit;
    CALDERA_PETSC(KSPGetTolerances(ksp, nullptr, nullptr, nullptr, &maxit));
    history.assign(std::min<PetscInt>(maxit, 100000) + 1, 0);
    CALDERA_PETSC(KSPSetResidualHistory(ksp, history.data(), static_cast<PetscInt>(history.size()), PETSC_TRUE));
  }

  ~Impl() {
    if (A) MatDestroy(&A);
    if (x) VecDestroy(&x);
    if (b) VecDestroy(&b);
    if (ksp) KSPDestroy(&ksp);
  }

  int material(std::size_t p) const { return static_cast<int>(P.data(P.material)[p]); }

  // The geometry (nodes, numbering, per-particle arrays) was built for this grid and these particles.
  bool builtFor(const BlockGrid<D>& g) const {
    return haveGeometry && grid == &g && L == g.localNodes() && O == g.ownedNodes() && np == P.size();
  }

  // ---------------------------------------------------------------------------------------------
  // Geometry: thermal mass, node states, numbering, operator.
  template <class K>
  void geometry(const BlockGrid<D>& g) {
    grid = &g;
    L = g.localNodes();
    O = g.ownedNodes();
    np = P.size();
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    const double* m = P.data(P.mass);
    const double* V0 = P.data(P.volume0);
    const Mat<D>* Fp = F >= 0 ? P.template as<Mat<D>>(F) : nullptr;
    const double* tp = P.data(T);
    hblock = stencilBlocks<D>(g, xp, np, gridWidth, K::width);
    const int* block = hblock.data();

    // Per-particle coefficients at theta_p. V_p = det(F) V0 when mechanics deforms the body.
    mc.resize(np);
    kv.resize(np);
    fixedT.assign(np, std::numeric_limits<double>::quiet_NaN());
    std::vector<double> Vp(np), input(np, 0.0);
    for (std::size_t p = 0; p < np; ++p) {
      const HeatCoefficients& k = coefficients.at(material(p));
      Vp[p] = Fp ? Fp[p].determinant() * V0[p] : V0[p];
      mc[p] = m[p] * k.specificHeat(tp[p]);
      kv[p] = k.conductivity(tp[p]) * Vp[p];
      for (const auto& r : setup.heat.fixed)
        if (insideBox<D>(xp[p], r.lower, r.upper)) fixedT[p] = r.temperature;
      for (const auto& s : setup.heat.sources)
        if (insideBox<D>(xp[p], s.lower, s.upper)) input[p] += s.power_density * Vp[p];
    }
    // Wall fluxes enter through the outermost particle layer facing the wall: a particle of
    // spacing s_p = V_p^(1/D) whose centre lies within s_p of the body's face gets eta * V_p / s_p
    // (its face area), spread by its own weights: h_i = sum_p N_i eta a_p.
    for (int w = 0; w < 2 * D; ++w) {
      const auto& flux = setup.walls[w].heat_flux;
      if (!flux || *flux == 0) continue;
      const int a = w / 2;
      const bool upper = w % 2;
      double face = upper ? -std::numeric_limits<double>::max() : std::numeric_limits<double>::max();
      for (std::size_t p = 0; p < np; ++p) {
        const double s = std::pow(Vp[p], 1.0 / D);
        face = upper ? std::max(face, xp[p][a] + 0.5 * s) : std::min(face, xp[p][a] - 0.5 * s);
      }
      CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &face, 1, MPI_DOUBLE, upper ? MPI_MAX : MPI_MIN, comm));
      for (std::size_t p = 0; p < np; ++p) {
        const double s = std::pow(Vp[p], 1.0 / D);
        const bool layer = upper ? xp[p][a] > face - s : xp[p][a] < face + s;
        if (layer) input[p] += *flux * Vp[p] / s;
      }
    }

    // P2G of [M, fixed mass, fixed mass * theta, H_ii, heat input].
    constexpr int C = 5;
    work.assign(L * C, 0.0);
    Stencil<D, K> st;
    for (std::size_t p = 0; p < np; ++p) {
      st.compute(g, xp[p], block[p]);
      const bool fixed = !std::isnan(fixedT[p]);
      for (int s = 0; s < st.size; ++s) {
        double* n = work.data() + static_cast<std::size_t>(st.node[s]) * C;
        const double w = st.weight[s];
        n[0] += w * mc[p];
        if (fixed) {
          n[1] += w * mc[p];
          n[2] += w * mc[p] * fixedT[p];
        }
        if constexpr (K::mls) n[3] += kv[p] * st.gradient[s].squaredNorm();
        else n[3] += kv[p] * lumpedEntry<D>(st, s, s, g.lattice().dx);
        n[4] += w * input[p];
      }
    }
    g.sumGhostsToOwners(work.data(), C);

    // Node states on owned nodes; prescribed temperatures from walls first, then fixed regions
    // (a node is held when fixed particles carry at least half of its thermal mass).
    M.assign(L, 0.0);
    Hdiag.assign(L, 0.0);
    source.assign(L, 0.0);
    state.assign(L, kInactive);
    prescribed.assign(L, 0.0);
    const auto& lat = g.lattice();
    const int layer = setup.boundary_cells;
    freeOwned.clear();
    int anyPrescribed = 0;
    for (std::size_t i = 0; i < O; ++i) {
      const double* n = work.data() + i * C;
      M[i] = n[0];
      Hdiag[i] = n[3];
      source[i] = n[4];
      if (!(n[0] > 0)) continue;
      state[i] = kFree;
      const IVec<D> c = g.nodeCoords(i);
      for (int a = 0; a < D && state[i] == kFree; ++a) {
        const auto& lo = setup.walls[2 * a].temperature;
        const auto& hi = setup.walls[2 * a + 1].temperature;
        if (lo && c[a] < layer) { state[i] = kPrescribed; prescribed[i] = *lo; }
        else if (hi && c[a] > lat.nodes[a] - 1 - layer) { state[i] = kPrescribed; prescribed[i] = *hi; }
      }
      if (state[i] == kFree && n[1] >= 0.5 * n[0]) {
        state[i] = kPrescribed;
        prescribed[i] = n[2] / n[1];
      }
      if (state[i] == kFree) freeOwned.push_back(static_cast<PetscInt>(i));
      else anyPrescribed = 1;
    }
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &anyPrescribed, 1, MPI_INT, MPI_MAX, comm));
    hasPrescribed = anyPrescribed;
    nLocal = static_cast<PetscInt>(freeOwned.size());
    first = 0;
    CALDERA_MPI(MPI_Exscan(&nLocal, &first, 1, MPIU_INT, MPI_SUM, comm));
    if (rank == 0) first = 0;
    CALDERA_MPI(MPI_Allreduce(&nLocal, &nGlobal, 1, MPIU_INT, MPI_SUM, comm));

    // Ghosts learn state, prescribed value, thermal mass and global id from their owners.
    constexpr int G = 4;
    work.assign(L * G, 0.0);
    for (std::size_t i = 0; i < O; ++i) {
      work[i * G + 0] = state[i];
      work[i * G + 1] = prescribed[i];
      work[i * G + 2] = M[i];
      work[i * G + 3] = -1;
    }
    for (PetscInt k = 0; k < nLocal; ++k) work[freeOwned[k] * G + 3] = static_cast<double>(first + k);
    g.copyOwnersToGhosts(work.data(), G);
    gid.assign(L, -1);
    for (std::size_t i = 0; i < L; ++i) {
      state[i] = static_cast<int>(work[i * G + 0]);
      prescribed[i] = work[i * G + 1];
      M[i] = work[i * G + 2];
      gid[i] = work[i * G + 3];
    }

    // Lifting of the prescribed values: (H theta_D) restricted to free rows, cached.
    lift.assign(O, 0.0);
    if (hasPrescribed) {
      work2.assign(L, 0.0);
      for (std::size_t i = 0; i < L; ++i)
        if (state[i] == kPrescribed) work2[i] = prescribed[i];
      applyH<K>(work2.data(), work.data());
      for (std::size_t i = 0; i < O; ++i) lift[i] = state[i] == kFree ? work[i] : 0.0;
    }

    const double t = now();
    if (matrixFree) buildShell();
    else assemble<K>();
    operatorSeconds += now() - t;
    haveGeometry = true;
  }

  // The COO pattern [H pairs..., mass diagonal of owned free rows] and H's values.
  template <class K>
  void assemble() {
    std::vector<PetscInt> I, J;
    std::vector<PetscScalar> V;
    conductivityEntries<D, K>(*grid, particleView(), kv.data(), state, gid, I, J, V);
    nH = I.size();
    for (PetscInt k = 0; k < nLocal; ++k) {
      I.push_back(first + k);
      J.push_back(first + k);
    }
    hval = std::move(V);
    // Reuse the matrix (and its communication pattern) when the pattern is unchanged.
    // Collective: MatSetPreallocationCOO and MatSetValuesCOO must be called by every rank alike.
    int changed = A && !shellIsA && I == cooI && J == cooJ ? 0 : 1;
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &changed, 1, MPI_INT, MPI_MAX, comm));
    if (changed) {
      resetSolver();
      CALDERA_PETSC(MatCreate(comm, &A));
      CALDERA_PETSC(MatSetSizes(A, nLocal, nLocal, nGlobal, nGlobal));
      CALDERA_PETSC(MatSetType(A, MATAIJ));
      CALDERA_PETSC(MatSetOptionsPrefix(A, "heat_"));
      CALDERA_PETSC_AS(InputError, MatSetFromOptions(A));
      cooI = std::move(I);
      cooJ = std::move(J);
      // PETSc may reorder its copies; ours stay to compare the next pattern against.
      std::vector<PetscInt> ci(cooI), cj(cooJ);
      CALDERA_PETSC(MatSetPreallocationCOO(A, static_cast<PetscCount>(ci.size()), ci.data(), cj.data()));
      CALDERA_PETSC(MatSetOption(A, MAT_SYMMETRIC, PETSC_TRUE));
      CALDERA_PETSC(MatSetOption(A, MAT_SPD, PETSC_TRUE));
      CALDERA_PETSC(MatCreateVecs(A, &x, &b));
      CALDERA_PETSC(KSPSetOperators(ksp, A, A));
      shellIsA = false;
    }
    coefM = coefH = matDt = -1;  // values must be (re)set
  }

  // A new operator (size or pattern changed): the KSP keeps its type and options but must drop the
  // preconditioner and work vectors built for the old size.
  void resetSolver() {
    if (A) {
      CALDERA_PETSC(KSPReset(ksp));
      CALDERA_PETSC(KSPSetResidualHistory(ksp, history.data(), static_cast<PetscInt>(history.size()), PETSC_TRUE));
      CALDERA_PETSC(MatDestroy(&A));
    }
    if (x) CALDERA_PETSC(VecDestroy(&x));
    if (b) CALDERA_PETSC(VecDestroy(&b));
  }

  static PetscErrorCode shellMult(::Mat S, ::Vec in, ::Vec out) {
    PetscFunctionBeginUser;
    Impl* self;
    PetscCall(MatShellGetContext(S, &self));
    try {
      PetscCall(self->multShell(in, out));
    } catch (const std::exception& e) {
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
    }
    PetscFunctionReturn(0);
  }
  static PetscErrorCode shellDiagonal(::Mat S, ::Vec d) {
    PetscFunctionBeginUser;
    Impl* self;
    PetscCall(MatShellGetContext(S, &self));
    PetscScalar* v;
    PetscCall(VecGetArray(d, &v));
    for (PetscInt k = 0; k < self->nLocal; ++k) {
      const PetscInt i = self->freeOwned[k];
      v[k] = self->coefM * self->M[i] / self->matDt + self->coefH * self->Hdiag[i];
    }
    PetscCall(VecRestoreArray(d, &v));
    PetscFunctionReturn(0);
  }
  PetscErrorCode multShell(::Vec in, ::Vec out) {
    PetscFunctionBeginUser;
    const PetscScalar* xi;
    PetscCall(VecGetArrayRead(in, &xi));
    work2.assign(L, 0.0);
    if (work.size() < L) work.resize(L);
    for (PetscInt k = 0; k < nLocal; ++k) work2[freeOwned[k]] = xi[k];
    PetscCall(VecRestoreArrayRead(in, &xi));
    grid->copyOwnersToGhosts(work2.data(), 1);
    withKernel(order, [&](auto k) { applyH<decltype(k)>(work2.data(), work.data()); });
    PetscScalar* y;
    PetscCall(VecGetArray(out, &y));
    for (PetscInt k = 0; k < nLocal; ++k) {
      const PetscInt i = freeOwned[k];
      y[k] = coefH * work[i] + coefM * M[i] / matDt * work2[i];
    }
    PetscCall(VecRestoreArray(out, &y));
    PetscFunctionReturn(0);
  }

  void buildShell() {
    PetscInt rows = -1;
    if (A) CALDERA_PETSC(MatGetLocalSize(A, &rows, nullptr));
    PetscInt grows = -1;
    if (A) CALDERA_PETSC(MatGetSize(A, &grows, nullptr));
    if (!A || !shellIsA || rows != nLocal || grows != nGlobal) {
      resetSolver();
      CALDERA_PETSC(MatCreateShell(comm, nLocal, nLocal, nGlobal, nGlobal, this, &A));
      CALDERA_PETSC(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))shellMult));
      CALDERA_PETSC(MatShellSetOperation(A, MATOP_MULT_TRANSPOSE, (void (*)(void))shellMult));
      CALDERA_PETSC(MatShellSetOperation(A, MATOP_GET_DIAGONAL, (void (*)(void))shellDiagonal));
      CALDERA_PETSC(MatSetOption(A, MAT_SYMMETRIC, PETSC_TRUE));
      CALDERA_PETSC(MatCreateVecs(A, &x, &b));
      CALDERA_PETSC(KSPSetOperators(ksp, A, A));
      shellIsA = true;
    }
    coefM = coefH = matDt = -1;
  }

  template <class K>
  void applyH(const double* in, double* out) {
    applyConductivity<D, K>(*grid, particleView(), kv.data(), state, in, out);
  }

  void setCoefficients(double cM, double cH, double dt) {
    if (cM == coefM && cH == coefH && dt == matDt) return;
    coefM = cM;
    coefH = cH;
    matDt = dt;
    if (matrixFree) {
      // Assembly bumps the operator's state, so the PC (the Jacobi diagonal) is rebuilt.
      CALDERA_PETSC(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
      CALDERA_PETSC(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
      return;
    }
    cooVal.resize(cooI.size());
    for (std::size_t k = 0; k < nH; ++k) cooVal[k] = cH * hval[k];
    for (PetscInt k = 0; k < nLocal; ++k) cooVal[nH + k] = cM * M[freeOwned[k]] / dt;
    CALDERA_PETSC(MatSetValuesCOO(A, cooVal.data(), INSERT_VALUES));
  }

  HeatParticles<D> particleView() const {
    return {P.template as<Vec<D>>(P.x), hblock.data(), mc.data(), fixedT.data(), np};
  }

  // ---------------------------------------------------------------------------------------------
  template <class K>
  HeatStepReport step(const BlockGrid<D>& g, double dt, long stepNo, bool moved) {
    HeatStepReport rep;
    double t0 = now();
    int local = moved || !builtFor(g);
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &local, 1, MPI_INT, MPI_MAX, comm));  // every rank alike
    const bool rebuild = local != 0;
    // Tables: the coefficients follow theta_p, so an unmoved grid rebuilds the operator on the same
    // nodes and numbering; the nodal state (FLIP, BDF2's increment) stays valid.
    const bool build = rebuild || kappaVaries || cVaries;
    if (build && mode == HeatOperator::Auto) matrixFree = chooser.next() == OperatorChoice::MatrixFree;
    operatorSeconds = 0;
    if (build) geometry<K>(g);
    rep.reassembled = build;
    if (rebuild) incrementValid = stateValid = false;
    if (pendingRestore && !moved && restored.nodal) takeRestoredNodes(P.data(T));
    pendingRestore = false;
    const bool persistent = stateValid && flipWeight == 1;

    // Integrator of this step. BDF2 starts with backward Euler and takes variable-step weights
    // from the ratio to the last dt (bdf2.hpp).
    const Bdf2Weights w = Bdf2Weights::of(dt / lastDt, integrator == HeatIntegrator::BDF2 && haveHistory);
    const bool bdf2 = w.secondOrder();
    const bool cn = integrator == HeatIntegrator::CrankNicolson;
    const double cM = w.next, cH = cn ? 0.5 : 1.0;

    // P2G of the energy: theta_i^n = sum m c N theta_p / M_i. BDF2's theta_i^{n-1} is theta_i^n
    // minus the last nodal increment while the grid is unchanged; after a rebuild it is the P2G of
    // theta_p^{n-1}, which P2G(G2P(.)) has smoothed once more (an O(dx^2) bias, see docs/heat.md).
    const bool historyFromParticles = bdf2 && !incrementValid;
    const int C = historyFromParticles ? 2 : 1;
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    double* tp = P.data(T);
    const double* tprev = Tprev >= 0 ? P.data(Tprev) : nullptr;
    const int* block = hblock.data();
    if (gradT >= 0 && stepNo == 0)
      estimateAffineGradients<D, K>(g, particleView(), M, state, tp, P.template as<Vec<D>>(gradT), work);
    const Vec<D>* gp = gradT >= 0 ? P.template as<Vec<D>>(gradT) : nullptr;
    const std::array<double, 2> bounds = temperatureBounds(comm, setup.heat, setup.walls, np, mc.data(), tp);
    Stencil<D, K> st;
    work.assign(L * C, 0.0);
    for (std::size_t p = 0; p < np; ++p) {
      st.compute(g, xp[p], block[p]);
      for (int s = 0; s < st.size; ++s) {
        double* n = work.data() + static_cast<std::size_t>(st.node[s]) * C;
        // Affine: theta_p + grad theta_p . (x_i - x_p). sum_i N_i (x_i - x_p) = 0, so the energy
        // sum_i M_i theta_i is sum_p m c theta_p whatever the gradients are.
        const double t = persistent ? tp[p] - particleLast[p] : gp ? tp[p] + gp[p].dot(st.offset[s]) : tp[p];
        n[0] += st.weight[s] * mc[p] * t;
        if (historyFromParticles) n[1] += st.weight[s] * mc[p] * tprev[p];
      }
    }
    g.sumGhostsToOwners(work.data(), C);
    theta.assign(L, 0.0);
    std::vector<double> thetaPrev(bdf2 ? O : 0);
    for (std::size_t i = 0; i < O; ++i)
      if (M[i] > 0) {
        theta[i] = work[i * C] / M[i] + (persistent ? nodalState[i] : 0.0);
        if (historyFromParticles) thetaPrev[i] = work[i * C + 1] / M[i];
        else if (bdf2) thetaPrev[i] = theta[i] - increment[i];
      }
    if (gp && !persistent && flipWeight > 0) projectOnGrid<D, K>(g, particleView(), tp, M, theta, work, work2);

    // Right-hand side on free owned nodes.
    //   BE:   M/dt theta^n                         + h - H_FD theta_D
    //   BDF2: M/dt ((1+w) theta^n - w^2/(1+w) theta^{n-1}) + h - H_FD theta_D
    //   CN:   M/dt theta^n - H_FF theta^n / 2      + h - H_FD theta_D
    std::vector<double> half;
    if (cn) {
      work2.assign(L, 0.0);
      for (std::size_t i = 0; i < O; ++i)
        if (state[i] == kFree) work2[i] = theta[i];
      g.copyOwnersToGhosts(work2.data(), 1);
      half.resize(L);
      applyH<K>(work2.data(), half.data());
    }
    rep.unknowns = static_cast<int>(nGlobal);
    if (nGlobal > 0) {
      const double tc = now();
      setCoefficients(cM, cH, dt);
      operatorSeconds += now() - tc;
      PetscScalar *bv, *xv;
      CALDERA_PETSC(VecGetArray(b, &bv));
      CALDERA_PETSC(VecGetArray(x, &xv));
      for (PetscInt k = 0; k < nLocal; ++k) {
        const PetscInt i = freeOwned[k];
        double r = source[i] - lift[i];
        if (bdf2) r += M[i] / dt * (w.current * theta[i] - w.previous * thetaPrev[i]);
        else r += M[i] / dt * theta[i];
        if (cn) r -= 0.5 * half[i];
        bv[k] = r;
        xv[k] = bdf2 ? w.extrapolate(theta[i], thetaPrev[i]) : theta[i];  // extrapolated first guess
      }
      CALDERA_PETSC(VecRestoreArray(b, &bv));
      CALDERA_PETSC(VecRestoreArray(x, &xv));
      double t1 = now();
      rep.assemble_seconds = t1 - t0;
      CALDERA_PETSC_AS(NumericalError, KSPSetUp(ksp));  // a solver that cannot work here: exit 3
      double t2 = now();
      rep.setup_seconds = t2 - t1;
      CALDERA_PETSC_AS(NumericalError, KSPSolve(ksp, b, x));
      rep.solve_seconds = now() - t2;
      ++solvesWith[matrixFree ? 1 : 0];
      KSPConvergedReason reason;
      PetscInt its;
      PetscReal res;
      CALDERA_PETSC(KSPGetConvergedReason(ksp, &reason));
      CALDERA_PETSC(KSPGetIterationNumber(ksp, &its));
      CALDERA_PETSC(KSPGetResidualNorm(ksp, &res));
      rep.iterations = static_cast<int>(its);
      rep.residual = res;
      PetscReal xnorm;
      CALDERA_PETSC(VecNorm(x, NORM_2, &xnorm));
      if (reason < 0 || !std::isfinite(xnorm)) fail(reason, its, res, stepNo, xnorm);
      const PetscScalar* sol;
      CALDERA_PETSC(VecGetArrayRead(x, &sol));
      thetaNew.assign(L, 0.0);
      for (PetscInt k = 0; k < nLocal; ++k) thetaNew[freeOwned[k]] = sol[k];
      CALDERA_PETSC(VecRestoreArrayRead(x, &sol));
    } else {
      thetaNew.assign(L, 0.0);
      rep.assemble_seconds = now() - t0;
    }
    for (std::size_t i = 0; i < O; ++i)
      if (state[i] == kPrescribed) thetaNew[i] = prescribed[i];
    increment.resize(O);
    for (std::size_t i = 0; i < O; ++i) increment[i] = thetaNew[i] - theta[i];
    incrementValid = true;
    // theta^n and theta^{n+1} to the ghosts in one exchange.
    work.assign(L * 2, 0.0);
    for (std::size_t i = 0; i < O; ++i) {
      work[2 * i] = theta[i];
      work[2 * i + 1] = thetaNew[i];
    }
    g.copyOwnersToGhosts(work.data(), 2);

    // G2P: blend of FLIP (theta_p += sum N (theta^{n+1} - theta^n)) and PIC (sum N theta^{n+1}).
    // Affine also sets the gradient sum grad Phi_i (theta_i - theta_p) with the operator's grad Phi
    // (MLS, or the hat gradient for linear); subtracting theta_p makes nodes outside the body
    // (inactive) count as theta_p instead of 0.
    double* tprevW = Tprev >= 0 ? P.data(Tprev) : nullptr;
    Vec<D>* gw = gradT >= 0 ? P.template as<Vec<D>>(gradT) : nullptr;
    const std::vector<double> start = cVaries ? std::vector<double>(tp, tp + np) : std::vector<double>();
    for (std::size_t p = 0; p < np; ++p) {
      st.compute(g, xp[p], block[p]);
      double pic = 0, inc = 0, wsum = 0;
      for (int s = 0; s < st.size; ++s) {
        const int i = st.node[s];
        if (state[i] == kInactive) continue;
        const double w = st.weight[s];
        pic += w * work[2 * i + 1];
        inc += w * (work[2 * i + 1] - work[2 * i]);
        wsum += w;
      }
      if (tprevW) tprevW[p] = tp[p];
      if (!std::isnan(fixedT[p])) {
        tp[p] = fixedT[p];
        if (gw) gw[p].setZero();
        continue;
      }
      if (!(wsum > 0)) {  // no thermal mass around (c = 0): keep the temperature
        if (gw) gw[p].setZero();
        continue;
      }
      tp[p] = flipWeight * (tp[p] + inc) + (1 - flipWeight) * pic / wsum;
      if (gw) {
        Vec<D> grad = Vec<D>::Zero();
        for (int s = 0; s < st.size; ++s)
          if (state[st.node[s]] != kInactive) grad += (work[2 * st.node[s] + 1] - tp[p]) * st.gradient[s];
        gw[p] = grad;
      }
    }
    rep.clipped = cVaries ? limitEnthalpies<K>(g, start, bounds, tp)
                          : limitTemperatures<D, K>(comm, g, xp, block, np, mc.data(), fixedT.data(), bounds[0],
                                                    bounds[1], tp, work).clipped;
    if (build && mode == HeatOperator::Auto && nGlobal > 0) measureOperator(rep);
    rep.matrix_free = matrixFree;
    particleLast.assign(tp, tp + np);
    nodalState.assign(thetaNew.begin(), thetaNew.begin() + O);
    stateValid = true;
    haveHistory = true;
    lastDt = dt;
    return rep;
  }

  // c(theta): G2P gave particle p the energy mc_p (theta_p - theta_p^n), with mc_p = m_p c(theta_p^n)
  // as in M, so that sum_p of it is sum_i M_i dtheta_i. Adding it to the enthalpy instead of
  // taking theta_p as it is makes sum m e(theta) exact. The bounds hold for the enthalpy
  // (e_p(lo) .. e_p(hi), per material), and the limiter moves energy m de between particles.
  // Returns the number of particles clipped.
  template <class K>
  long limitEnthalpies(const BlockGrid<D>& g, const std::vector<double>& start, const std::array<double, 2>& bounds,
                       double* tp) {
    const double* m = P.data(P.mass);
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    std::vector<double> e(np), lo(np), hi(np);
    for (std::size_t p = 0; p < np; ++p) {
      const HeatCoefficients& k = coefficients.at(material(p));
      e[p] = k.enthalpy(start[p]) + k.specificHeat(start[p]) * (tp[p] - start[p]);
      lo[p] = k.enthalpy(bounds[0]);
      hi[p] = k.enthalpy(bounds[1]);
    }
    const LimiterBounds b{bounds[0], bounds[1], lo.data(), hi.data()};
    const LimiterReport lim = limitTemperatures<D, K>(comm, g, xp, hblock.data(), np, m, fixedT.data(), b, e.data(), work);
    for (std::size_t p = 0; p < np; ++p)
      if (std::isnan(fixedT[p])) tp[p] = coefficients.at(material(p)).temperature(e[p]);
    return lim.clipped;
  }

  // The solve's cost split as the choice predicts it: paid once per build (operator, values, PC
  // set-up) and per iteration. Maxed over ranks, so that every rank makes the same next choice.
  void measureOperator(const HeatStepReport& r) {
    double c[2] = {operatorSeconds + r.setup_seconds, r.solve_seconds / std::max(r.iterations, 1)};
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, c, 2, MPI_DOUBLE, MPI_MAX, comm));
    chooser.record(matrixFree ? OperatorChoice::MatrixFree : OperatorChoice::Assembled, c[0], c[1], r.iterations);
  }

  std::int64_t globalNode(std::size_t i) const {
    const IVec<D> c = grid->nodeCoords(i);
    std::int64_t k = 0;
    for (int a = D - 1; a >= 0; --a) k = k * grid->lattice().nodes[a] + c[a];
    return k;
  }

  // theta^n of the next step on an unchanged grid: the nodal state plus the P2G of what other
  // effects did to theta_p since our G2P, summed exactly as step() sums it.
  template <class K>
  std::vector<double> nextNodalState() const {
    std::vector<double> n(L, 0.0);
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    const double* tp = P.data(T);
    Stencil<D, K> st;
    for (std::size_t p = 0; p < np; ++p) {
      st.compute(*grid, xp[p], hblock[p]);  // the heat stencil's block, as step() sums it
      for (int s = 0; s < st.size; ++s) n[st.node[s]] += st.weight[s] * mc[p] * (tp[p] - particleLast[p]);
    }
    grid->sumGhostsToOwners(n.data(), 1);
    for (std::size_t i = 0; i < O; ++i) n[i] = M[i] > 0 ? n[i] / M[i] + nodalState[i] : 0.0;
    return n;
  }

  // The restored nodal state on this rank's owned nodes; particleLast = theta_p, so the next P2G
  // of the difference is exactly zero and theta^n is the stored value.
  void takeRestoredNodes(const double* tp) {
    nodalState.assign(O, 0.0);
    increment.assign(O, 0.0);
    for (std::size_t i = 0; i < O; ++i) {
      const auto it = std::lower_bound(restored.node.begin(), restored.node.end(), globalNode(i));
      if (it == restored.node.end() || *it != globalNode(i)) {
        if (M[i] > 0) throw InputError("heat restart: node " + std::to_string(globalNode(i)) +
                                       " has thermal mass but no stored state");
        continue;
      }
      const std::size_t k = static_cast<std::size_t>(it - restored.node.begin());
      nodalState[i] = restored.theta[k];
      increment[i] = restored.increment[k];
    }
    particleLast.assign(tp, tp + np);
    stateValid = incrementValid = true;
  }

  [[noreturn]] void fail(KSPConvergedReason reason, PetscInt its, PetscReal res, long stepNo, double xnorm) {
    PetscInt n = 0;
    const PetscReal* h = nullptr;
    KSPGetResidualHistory(ksp, &h, &n);
    std::ostringstream os;
    os << "heat solve failed at step " << stepNo << ": ";
    if (reason < 0) os << "KSP reason " << KSPConvergedReasons[reason] << " (" << reason << ")";
    else os << "solution is not finite (norm " << xnorm << ")";
    os << " after " << its << " iterations, residual " << res << "; residual history:";
    for (PetscInt k = 0; k < n; ++k) {
      if (n > 40 && k == 20) {
        os << " ...";
        k = n - 20;
      }
      os << ' ' << h[k];
    }
    throw NumericalError(os.str());
  }
};

template <int D>
HeatConduction<D>::HeatConduction(MPI_Comm comm, const HeatSetup& setup, Particles<D>& particles, FieldId temperature,
                                  FieldId deformation)
    : impl_(std::make_unique<Impl>(comm, setup, particles, temperature, deformation)) {}

template <int D>
HeatConduction<D>::~HeatConduction() = default;

template <int D>
HeatStepReport HeatConduction<D>::advance(const BlockGrid<D>& grid, double dt, long step, bool moved) {
  if (!(dt > 0)) throw NumericalError("heat: time step must be positive, got " + std::to_string(dt));
  return withKernel(impl_->order, [&](auto k) { return impl_->template step<decltype(k)>(grid, dt, step, moved); });
}

template <int D>
double HeatConduction<D>::thermalEnergy() const {
  const auto& P = impl_->P;
  const double* m = P.data(P.mass);
  const double* t = P.data(impl_->T);
  double e = 0;  // sum m_p e(theta_p), e = c theta for a constant c
  for (std::size_t p = 0; p < P.size(); ++p) e += m[p] * impl_->coefficients.at(impl_->material(p)).enthalpy(t[p]);
  CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, impl_->comm));
  return e;
}

template <int D>
HeatHistory HeatConduction<D>::history(bool moved) const {
  const Impl& m = *impl_;
  HeatHistory h;
  h.last_dt = m.lastDt;
  h.have_history = m.haveHistory;
  h.operator_choice = m.chooser;
  // After particles moved (a mechanics step since the last solve re-activated the grid and sorted
  // them) the nodal state belongs to a geometry that is gone, and the next advance() rebuilds anyway.
  int nodal = !moved && m.builtFor(*m.grid) && (m.stateValid || m.incrementValid) ? 1 : 0;
  CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &nodal, 1, MPI_INT, MPI_MIN, m.comm));
  h.nodal = nodal != 0;
  if (!h.nodal) return h;
  std::vector<double> theta(m.O, 0.0);
  if (m.stateValid) theta = withKernel(m.order, [&](auto k) { return m.template nextNodalState<decltype(k)>(); });
  // (node, theta, increment) of the owned nodes with thermal mass, gathered on rank 0 and sorted.
  std::vector<double> mine;
  for (std::size_t i = 0; i < m.O; ++i)
    if (m.M[i] > 0) {
      mine.push_back(static_cast<double>(m.globalNode(i)));
      mine.push_back(theta[i]);
      mine.push_back(m.incrementValid ? m.increment[i] : 0.0);
    }
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(m.ranks), offsets(m.ranks, 0);
  CALDERA_MPI(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, m.comm));
  for (int r = 1; r < m.ranks; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<double> all(m.rank == 0 ? offsets.back() + counts.back() : 0);
  CALDERA_MPI(MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                          m.comm));
  std::vector<std::size_t> order(all.size() / 3);
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all[3 * a] < all[3 * b]; });
  for (std::size_t k : order) {
    h.node.push_back(static_cast<std::int64_t>(all[3 * k]));
    h.theta.push_back(all[3 * k + 1]);
    h.increment.push_back(all[3 * k + 2]);
  }
  return h;
}

template <int D>
void HeatConduction<D>::restoreHistory(const HeatHistory& h) {
  Impl& m = *impl_;
  m.lastDt = h.last_dt;
  m.haveHistory = h.have_history;
  m.chooser = h.operator_choice;
  m.restored = h;
  m.pendingRestore = true;
}

template <int D>
::Mat HeatConduction<D>::operatorMatrix(const BlockGrid<D>& grid, double coefM, double coefH, double dt) {
  withKernel(impl_->order, [&](auto k) { impl_->template geometry<decltype(k)>(grid); });
  if (impl_->nGlobal > 0) impl_->setCoefficients(coefM, coefH, dt);
  return impl_->A;
}

template <int D>
std::vector<typename HeatConduction<D>::Unknown> HeatConduction<D>::unknowns() const {
  std::vector<Unknown> u;
  for (PetscInt k = 0; k < impl_->nLocal; ++k) {
    const PetscInt i = impl_->freeOwned[k];
    u.push_back({impl_->first + k, impl_->grid->nodeCoords(i), impl_->M[i]});
  }
  return u;
}

template <int D>
std::string HeatConduction<D>::operatorSummary() const {
  const Impl& m = *impl_;
  std::ostringstream os;
  os << std::setprecision(3);
  if (m.mode == HeatOperator::Assembled) os << "assembled (heat.operator)";
  else if (m.mode == HeatOperator::MatrixFree) os << "matrix_free (heat.operator)";
  else {
    const OperatorChoice& c = m.chooser;
    os << "auto: per solve from running measurements";
    if (c.cost[OperatorChoice::MatrixFree].measuredAt < 0) os << " (fewer than two operator builds: nothing measured against)";
    else
      os << " (last measured: assembled " << 1e3 * c.cost[0].fixed << " ms + " << 1e3 * c.cost[0].perIteration
         << " ms per iteration, matrix_free " << 1e3 * c.cost[1].fixed << " ms + " << 1e3 * c.cost[1].perIteration
         << " ms per iteration; last solve " << c.lastIterations << " iterations)";
  }
  os << "; solves: " << m.solvesWith[0] << " assembled, " << m.solvesWith[1] << " matrix_free";
  return os.str();
}

template <int D>
KSP HeatConduction<D>::solver() const {
  return impl_->ksp;
}

template class HeatConduction<2>;
template class HeatConduction<3>;

}  // namespace caldera
