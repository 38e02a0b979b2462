// The mechanics of one time step in three stages, for both integrators (docs/architecture.md):
//   toGrid       P2G of mass and momentum (explicit: with the MLS stress impulse), and the grid
//                velocity before the update for the FLIP part of G2P;
//   solveGrid    the grid velocities at the end of the step: explicit, v = p/m + dt g and the
//                walls; implicit, backward Euler as the minimum of the incremental potential
//                (mechanics/backward_euler.hpp), then friction and separation at the walls;
//   toParticles  G2P (v, C, x, F) and, while F is in cache, the constitutive update.
#pragma once
#include "core/stage_timers.hpp"
#include "grid/block_grid.hpp"
#include "physics/constitutive_response.hpp"
#include "transfer/momentum_transfer.hpp"

#include <memory>

namespace caldera {

template <int D> class BackwardEuler;

template <int D>
class MomentumIntegrator {
 public:
  MomentumIntegrator(MPI_Comm comm, const Scene& scene, const BlockGrid<D>& grid, const MomentumFields<D>& fields,
                     ConstitutiveResponse<D>& response, StageTimers& timers);
  ~MomentumIntegrator();

  void toGrid(const Particles<D>& P, double dt);
  // Returns the step taken: an implicit solve that fails is retried with half the step, up to
  // kRetries times (each reported on rank 0), then throws NumericalError naming SNES's reason.
  double solveGrid(const Particles<D>& P, double dt);
  static constexpr int kRetries = 4;
  void toParticles(Particles<D>& P, double dt);

  const MomentumFields<D>& fields() const { return fields_; }
  const BackwardEuler<D>* implicitSolver() const { return implicit_.get(); }  // null when explicit
  BackwardEuler<D>* implicitSolver() { return implicit_.get(); }
  // P2G and the implicit solve's set-up for a step of dt, without solving (the derivative tests).
  void prepareImplicit(const Particles<D>& P, double dt);

 private:
  const Scene& scene_;
  const BlockGrid<D>& grid_;
  int rank_ = 0;
  MomentumFields<D> fields_;
  ConstitutiveResponse<D>& response_;
  StageTimers& timers_;
  Vec<D> gravity_ = Vec<D>::Zero();
  std::vector<double> momentum_;  // grid [m, mv] per node, after solveGrid [m, v]
  std::vector<double> remapped_;  // linear B-splines: grid [m, m v*] remapped from the particles
  std::vector<double> previous_;  // flip_blend > 0: grid [m, v^n] before the update (FLIP part of G2P)
  std::unique_ptr<BackwardEuler<D>> implicit_;
};

}  // namespace caldera
