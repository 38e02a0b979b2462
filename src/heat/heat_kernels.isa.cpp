// Compiled once per instruction set, in namespace caldera::CALDERA_ISA_NS (CMakeLists.txt); see
// mechanics/momentum_kernels.isa.cpp.
#include "heat/heat_kernels.hpp"

#ifndef CALDERA_ISA_NS
#error "heat_kernels.isa.cpp is compiled with -DCALDERA_ISA_NS=<namespace>"
#endif

namespace caldera::CALDERA_ISA_NS {

#include "core/isa_flatten.hpp"

template <int D, class K>
HeatKernels<D, K> heatKernels() {
  return {&Flat<&conductivityEntries<D, K>>::call, &Flat<&applyConductivity<D, K>>::call,
          &Flat<&energyToGrid<D, K>>::call, &Flat<&temperatureToParticles<D, K>>::call};
}

template HeatKernels<2, BSpline<1>> heatKernels<2, BSpline<1>>();
template HeatKernels<2, BSpline<2>> heatKernels<2, BSpline<2>>();
template HeatKernels<2, BSpline<3>> heatKernels<2, BSpline<3>>();
template HeatKernels<3, BSpline<1>> heatKernels<3, BSpline<1>>();
template HeatKernels<3, BSpline<2>> heatKernels<3, BSpline<2>>();
template HeatKernels<3, BSpline<3>> heatKernels<3, BSpline<3>>();

}  // namespace caldera::CALDERA_ISA_NS
