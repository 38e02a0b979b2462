// The PETSc side of heat (docs/heat.md, "Assembly, reuse, matrix-free"): the operator
// coefM M/dt + coefH H on the free nodes of a HeatGeometry, as an MPIAIJ matrix by COO (the Mat and
// its communication reused while the pattern holds) or as a MATSHELL whose MatMult is a particle
// pass, and the "-heat_" KSP (CG, Jacobi by default), made once and reused.
#pragma once
#include "core/error.hpp"
#include "core/petsc_check.hpp"
#include "core/petsc_handle.hpp"
#include "heat/heat_geometry.hpp"
#include "heat/heat_operator.hpp"
#include "heat/ksp_tolerances.hpp"
#include "particles/particles.hpp"
#include "transfer/stencil.hpp"

#include <petscksp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <vector>

namespace caldera {

inline double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <int D>
class HeatSolver {
 public:
  // Owned: a constructor that throws after KSPCreate (a refused -heat_ option) leaks nothing.
  MatHandle A;
  VecHandle x, b;  // solution (first guess in) and right-hand side
  KspHandle ksp;
  double coefM = -1, coefH = -1, matDt = -1;  // what A currently holds: coefM M/dt + coefH H

  // order: heat's B-spline order (the shell's particle pass).
  HeatSolver(MPI_Comm c, int kernelOrder) : comm(c), order(kernelOrder) {
    CALDERA_PETSC(KSPCreate(comm, ksp.out()));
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
    checkKspTolerances(ksp);
    PetscInt maxit;
    CALDERA_PETSC(KSPGetTolerances(ksp, nullptr, nullptr, nullptr, &maxit));
    history.assign(std::min<PetscInt>(maxit, 100000) + 1, 0);
    CALDERA_PETSC(KSPSetResidualHistory(ksp, history.data(), static_cast<PetscInt>(history.size()), PETSC_TRUE));
  }
  HeatSolver(const HeatSolver&) = delete;
  HeatSolver& operator=(const HeatSolver&) = delete;

  // The COO pattern [H pairs..., mass diagonal of owned free rows] and H's values.
  template <class K>
  void assemble(const HeatGeometry<D>& g, const Particles<D>& P) {
    geo = &g;
    particles = &P;
    const PetscInt nLocal = g.nLocal, nGlobal = g.nGlobal, first = g.first;
    std::vector<PetscInt> I, J;
    std::vector<PetscScalar> V;
    heatKernels<D, K>().conductivityEntries(*g.grid, g.particles(P.template as<Vec<D>>(P.x)), g.kv.data(), g.state, g.gid, I, J, V);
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
      CALDERA_PETSC(MatCreate(comm, A.out()));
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
      CALDERA_PETSC(MatCreateVecs(A, x.out(), b.out()));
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
      A.reset();
    }
    x.reset();
    b.reset();
  }

  static PetscErrorCode shellMult(::Mat S, ::Vec in, ::Vec out) {
    PetscFunctionBeginUser;
    HeatSolver* self;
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
    HeatSolver* self;
    PetscCall(MatShellGetContext(S, &self));
    PetscScalar* v;
    PetscCall(VecGetArray(d, &v));
    const HeatGeometry<D>& g = *self->geo;
    for (PetscInt k = 0; k < g.nLocal; ++k) {
      const PetscInt i = g.freeOwned[k];
      v[k] = self->coefM * g.M[i] / self->matDt + self->coefH * g.Hdiag[i];
    }
    PetscCall(VecRestoreArray(d, &v));
    PetscFunctionReturn(0);
  }
  PetscErrorCode multShell(::Vec in, ::Vec out) {
    PetscFunctionBeginUser;
    const PetscScalar* xi;
    PetscCall(VecGetArrayRead(in, &xi));
    const HeatGeometry<D>& g = *geo;
    const std::size_t L = g.L;
    work2.assign(L, 0.0);
    if (work.size() < L) work.resize(L);
    for (PetscInt k = 0; k < g.nLocal; ++k) work2[g.freeOwned[k]] = xi[k];
    PetscCall(VecRestoreArrayRead(in, &xi));
    g.grid->copyOwnersToGhosts(work2.data(), 1);
    const Vec<D>* x = particles->template as<Vec<D>>(particles->x);
    withKernel(order, [&](auto k) { g.template applyH<decltype(k)>(x, work2.data(), work.data()); });
    PetscScalar* y;
    PetscCall(VecGetArray(out, &y));
    for (PetscInt k = 0; k < g.nLocal; ++k) {
      const PetscInt i = g.freeOwned[k];
      y[k] = coefH * work[i] + coefM * g.M[i] / matDt * work2[i];
    }
    PetscCall(VecRestoreArray(out, &y));
    PetscFunctionReturn(0);
  }

  void buildShell(const HeatGeometry<D>& g, const Particles<D>& P) {
    geo = &g;
    particles = &P;
    const PetscInt nLocal = g.nLocal, nGlobal = g.nGlobal;
    PetscInt rows = -1;
    if (A) CALDERA_PETSC(MatGetLocalSize(A, &rows, nullptr));
    PetscInt grows = -1;
    if (A) CALDERA_PETSC(MatGetSize(A, &grows, nullptr));
    if (!A || !shellIsA || rows != nLocal || grows != nGlobal) {
      resetSolver();
      CALDERA_PETSC(MatCreateShell(comm, nLocal, nLocal, nGlobal, nGlobal, this, A.out()));
      CALDERA_PETSC(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))shellMult));
      CALDERA_PETSC(MatShellSetOperation(A, MATOP_MULT_TRANSPOSE, (void (*)(void))shellMult));
      CALDERA_PETSC(MatShellSetOperation(A, MATOP_GET_DIAGONAL, (void (*)(void))shellDiagonal));
      CALDERA_PETSC(MatSetOption(A, MAT_SYMMETRIC, PETSC_TRUE));
      CALDERA_PETSC(MatCreateVecs(A, x.out(), b.out()));
      CALDERA_PETSC(KSPSetOperators(ksp, A, A));
      shellIsA = true;
    }
    coefM = coefH = matDt = -1;
  }

  void setCoefficients(double cM, double cH, double dt) {
    const HeatGeometry<D>& g = *geo;
    if (cM == coefM && cH == coefH && dt == matDt) return;
    coefM = cM;
    coefH = cH;
    matDt = dt;
    if (shellIsA) {
      // Assembly bumps the operator's state, so the PC (the Jacobi diagonal) is rebuilt.
      CALDERA_PETSC(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
      CALDERA_PETSC(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
      return;
    }
    cooVal.resize(cooI.size());
    for (std::size_t k = 0; k < nH; ++k) cooVal[k] = cH * hval[k];
    for (PetscInt k = 0; k < g.nLocal; ++k) cooVal[nH + k] = cM * g.M[g.freeOwned[k]] / dt;
    CALDERA_PETSC(MatSetValuesCOO(A, cooVal.data(), INSERT_VALUES));
  }

  // KSPSetUp and KSPSolve on b, x; the report gets the times, iterations and residual. Throws
  // NumericalError (KSP reason, residual history) when the solve fails or is not finite.
  void solve(long stepNo, HeatStepReport& rep) {
    double t1 = wallSeconds();
    CALDERA_PETSC_AS(NumericalError, KSPSetUp(ksp));  // a solver that cannot work here: exit 3
    double t2 = wallSeconds();
    rep.setup_seconds = t2 - t1;
    CALDERA_PETSC_AS(NumericalError, KSPSolve(ksp, b, x));
    rep.solve_seconds = wallSeconds() - t2;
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
  }

 private:
  MPI_Comm comm;
  int order;
  const HeatGeometry<D>* geo = nullptr;  // what A was built for
  const Particles<D>* particles = nullptr;
  bool shellIsA = false;  // A is the MATSHELL
  // Assembled operator: COO entries [H pairs..., mass diagonal of owned free rows].
  std::vector<PetscInt> cooI, cooJ;
  std::vector<PetscScalar> hval, cooVal;
  std::size_t nH = 0;
  std::vector<PetscReal> history;
  std::vector<double> work, work2;  // the shell's scratch

  [[noreturn]] void fail(KSPConvergedReason reason, PetscInt its, PetscReal res, long stepNo, double xnorm) {
    PetscInt n = 0;
    const PetscReal* h = nullptr;
    CALDERA_PETSC(KSPGetResidualHistory(ksp, &h, &n));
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

}  // namespace caldera
