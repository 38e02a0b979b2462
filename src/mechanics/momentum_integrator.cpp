#include "mechanics/momentum_integrator.hpp"

#include "mechanics/backward_euler.hpp"
#include "mechanics/momentum_kernels.hpp"
#include "physics/grid_velocity.hpp"

#include <iostream>

namespace caldera {

template <int D>
MomentumIntegrator<D>::MomentumIntegrator(MPI_Comm comm, const Scene& scene, const BlockGrid<D>& grid,
                                          const MomentumFields<D>& fields, ConstitutiveResponse<D>& response,
                                          StageTimers& timers)
    : scene_(scene), grid_(grid), fields_(fields), response_(response), timers_(timers) {
  CALDERA_MPI(MPI_Comm_rank(comm, &rank_));
  if (scene.has(Effect::Gravity))
    for (int a = 0; a < D && a < static_cast<int>(scene.gravity.size()); ++a) gravity_[a] = scene.gravity[a];
  if (scene.momentum_integrator == MomentumIntegration::Implicit)
    implicit_ = std::make_unique<BackwardEuler<D>>(comm, scene, grid, fields, response, timers);
}

template <int D>
MomentumIntegrator<D>::~MomentumIntegrator() = default;

template <int D>
void MomentumIntegrator<D>::toGrid(const Particles<D>& P, double dt) {
  const int order = static_cast<int>(scene_.kernel);
  momentum_.assign(grid_.localNodes() * (D + 1), 0.0);
  {
    // The implicit step takes the stress from the solve: its P2G carries momentum only.
    auto t = timers_.scope(Stage::P2G);
    momentumKernels<D>().momentumToGrid(order, grid_, P, fields_, implicit_ ? 0.0 : dt, momentum_.data());
  }
  {
    auto t = timers_.scope(Stage::Halo);
    grid_.sumGhostsToOwners(momentum_.data(), D + 1);
  }
  if (scene_.flip_blend > 0) {  // v^n for G2P's FLIP part, ghosts included
    previous_.assign(momentum_.size(), 0.0);
    {
      auto t = timers_.scope(Stage::P2G);
      momentumKernels<D>().velocityToGrid(order, grid_, P, fields_, previous_.data());
    }
    auto t = timers_.scope(Stage::Halo);
    grid_.sumGhostsToOwners(previous_.data(), D + 1);
    velocityFromMomentum<D>(grid_, previous_.data());
    grid_.copyOwnersToGhosts(previous_.data(), D + 1);
  }
}

template <int D>
double MomentumIntegrator<D>::solveGrid(const Particles<D>& P, double dt) {
  if (!implicit_) {
    auto t = timers_.scope(Stage::Grid);
    updateGridVelocity<D>(grid_, scene_, gravity_, dt, momentum_.data());
  }
  for (int retry = 1; implicit_; ++retry) {
    try {
      implicit_->solve(P, dt, gravity_, momentum_.data());
      break;
    } catch (const NewtonFailure& e) {  // on every rank: SNES's reason is collective
      if (retry > kRetries)
        throw NumericalError(std::string(e.what()) + "; no convergence after " + std::to_string(kRetries) +
                             " halvings of the step (see docs/implicit.md, \"When Newton fails\")");
      if (rank_ == 0) std::cerr << "caldera: " << e.what() << "; retry " << retry << "/" << kRetries << " with dt = " << dt / 2 << "\n";
      dt /= 2;
      implicit_->countRetry();
    }
  }
  auto t = timers_.scope(Stage::Halo);
  grid_.copyOwnersToGhosts(momentum_.data(), D + 1);
  return dt;
}

template <int D>
void MomentumIntegrator<D>::toParticles(Particles<D>& P, double dt) {
  withKernel(static_cast<int>(scene_.kernel), [&](auto kernel) {
    using Kernel = decltype(kernel);
    // G2P and, particle by particle while its F is in cache, the constitutive update: the stress
    // and wave speed (and the projection) of the state at the end of this step.
    auto t = timers_.scope(Stage::G2P);
    const double* gradientNodes = momentum_.data();
    if constexpr (!Kernel::mls) {  // linear B-splines: C from the remapped grid velocity (momentum_transfer.hpp)
      remapped_.assign(momentum_.size(), 0.0);
      remapVelocityToGrid<D, Kernel>(grid_, P, fields_, momentum_.data(), remapped_.data());
      grid_.sumGhostsToOwners(remapped_.data(), D + 1);
      updateGridVelocity<D>(grid_, scene_, Vec<D>::Zero(), 0.0, remapped_.data());
      grid_.copyOwnersToGhosts(remapped_.data(), D + 1);
      gradientNodes = remapped_.data();
    }
    const auto c = momentumKernels<D>().toParticles(static_cast<int>(scene_.kernel), grid_, P, fields_, dt,
                                                    momentum_.data(), gradientNodes,
                                                    FlipPart{scene_.flip_blend, previous_.data()}, response_);
    if (response_.sand()) timers_.countWithin(Stage::Plasticity, Stage::G2P, c.plasticity);
    timers_.countWithin(Stage::Stress, Stage::G2P, c.stress);
  });
}

template <int D>
void MomentumIntegrator<D>::prepareImplicit(const Particles<D>& P, double dt) {
  toGrid(P, dt);
  implicit_->prepare(P, dt, gravity_, momentum_.data());
}

template class MomentumIntegrator<2>;
template class MomentumIntegrator<3>;

}  // namespace caldera
