// Compiled once per instruction set, in namespace caldera::CALDERA_ISA_NS (CMakeLists.txt). Each
// entry is flattened: the kernels' inline functions (SVD, return mapping, stencils, Eigen) are
// inlined into it, so they are compiled with this file's flags and no out-of-line copy shared
// with another level's file is emitted (tests/isa_symbols.sh checks the object files).
#include "mechanics/momentum_kernels.hpp"

#ifndef CALDERA_ISA_NS
#error "momentum_kernels.isa.cpp is compiled with -DCALDERA_ISA_NS=<namespace>"
#endif

namespace caldera::CALDERA_ISA_NS {

#include "core/isa_flatten.hpp"

template <int D>
CALDERA_FLATTEN void momentumToGrid(int order, const BlockGrid<D>& grid, const Particles<D>& P,
                                    const MomentumFields<D>& f, double dt, double* nodes) {
  withKernel(order, [&](auto k) { transferMomentumToGrid<D, decltype(k)>(grid, P, f, dt, nodes); });
}

template <int D>
CALDERA_FLATTEN void velocityToGrid(int order, const BlockGrid<D>& grid, const Particles<D>& P,
                                    const MomentumFields<D>& f, double* nodes) {
  withKernel(order, [&](auto k) { transferVelocityToGrid<D, decltype(k)>(grid, P, f, nodes); });
}

template <int D>
CALDERA_FLATTEN typename ConstitutiveResponse<D>::Seconds toParticles(
    int order, const BlockGrid<D>& grid, Particles<D>& P, const MomentumFields<D>& f, double dt, const double* nodes,
    const double* gradientNodes, const FlipPart& flip, ConstitutiveResponse<D>& response) {
  return withKernel(order, [&](auto k) {
    return response.update(P, dt, [&](auto& update) {
      transferVelocityToParticles<D, decltype(k)>(grid, P, f, dt, nodes, gradientNodes, flip, update);
    });
  });
}

template <int D>
MomentumKernels<D> momentumKernels() {
  return {&momentumToGrid<D>, &velocityToGrid<D>, &toParticles<D>};
}

template MomentumKernels<2> momentumKernels<2>();
template MomentumKernels<3> momentumKernels<3>();

}  // namespace caldera::CALDERA_ISA_NS
