// Backward Euler on the grid velocities (docs/physics.md §4, docs/implicit.md): the velocities v of the nodes with mass at the
// end of the step minimise the incremental potential
//     E(v) = Σ_i ½ m_i |v_i − v_i*|² + Σ_p V_p⁰ ψ(F_p(v)),   F_p(v) = (I + dt Σ_i v_i ∇Φ_iᵀ) F_pⁿ,
// with v* = p/m + dt g. Newton on PETSc SNES (options prefix -momentum_; newtonls whose line search
// minimises E), each Newton direction from CG on the projected Hessian M + dt² Σ_p V_p⁰ Gᵀ ∂²ψ/∂F² G,
// matrix-free (a MATSHELL) or assembled (block size D). Plasticity is not part of the solve: G2P
// and the return mapping follow it as in the explicit step.
//
// Walls: a sticky node's velocity and a slip node's normal component are fixed in the solve (as
// is the normal of a separating node whose predictor moves into its wall); after the solve each
// walled node gets the explicit step's wall condition applied to the velocity it would have without
// its constraint, v − r/m with r the constraint's reaction (the unconstrained gradient): friction
// from the normal impulse, and separation where the wall would have to pull.
#pragma once
#include "core/error.hpp"
#include "core/stage_timers.hpp"
#include "grid/block_grid.hpp"
#include "physics/constitutive_response.hpp"
#include "transfer/momentum_transfer.hpp"

#include <memory>
#include <vector>

namespace caldera {

// What the solves did (global counts).
// (Their times are the stage timers' newton, hessian and precond.)
struct NewtonReport {
  long solves = 0, newton = 0, krylov = 0, retries = 0;  // cumulative
};

// A Newton solve that did not converge; the caller retries a shorter step or stops (exit 3).
struct NewtonFailure : NumericalError {
  using NumericalError::NumericalError;
};

template <int D> class BackwardEulerSolver;

template <int D>
class BackwardEuler {
 public:
  BackwardEuler(MPI_Comm comm, const Scene& scene, const BlockGrid<D>& grid, const MomentumFields<D>& fields,
                const ConstitutiveResponse<D>& response, StageTimers& timers);
  ~BackwardEuler();

  // nodes: [m, m v] per owned node from P2G (without the stress impulse); on return [m, v^{n+1}].
  // Throws NewtonFailure (nodes untouched) when SNES does not converge. Collective.
  void solve(const Particles<D>& P, double dt, const Vec<D>& gravity, double* nodes);
  const NewtonReport& report() const;
  void countRetry();

  // The pieces SNES sees, for the derivative tests; vectors hold this rank's unknowns (D per owned
  // node with mass). After prepare(), predictor() is v* with the walls' fixed components at 0.
  void prepare(const Particles<D>& P, double dt, const Vec<D>& gravity, const double* nodes);
  std::vector<double> predictor() const;
  double energy(const std::vector<double>& v);
  std::vector<double> gradient(const std::vector<double>& v);
  void hessianAt(const std::vector<double>& v);  // evaluates (and assembles) the Hessian at v
  std::vector<double> hessianProduct(const std::vector<double>& d);  // with the matrix SNES uses
  std::vector<double> hessianDiagonal();                             // its diagonal (Jacobi)
  void projectHessian(bool project);  // false: the exact Hessian (tests)

 private:
  std::unique_ptr<BackwardEulerSolver<D>> solver_;
};

}  // namespace caldera
