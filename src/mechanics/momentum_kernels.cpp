#include "mechanics/momentum_kernels.hpp"

#include "core/isa.hpp"

namespace caldera {

template <int D>
const MomentumKernels<D>& momentumKernels() {
  static const MomentumKernels<D> table = [] {
    switch (activeIsa()) {
#ifndef CALDERA_NATIVE_BUILD
      case Isa::Avx512: return isa_avx512::momentumKernels<D>();
      case Isa::Avx2: return isa_avx2::momentumKernels<D>();
#endif
      default: return isa_default::momentumKernels<D>();  // a native build compiles only this one
    }
  }();
  return table;
}

template const MomentumKernels<2>& momentumKernels<2>();
template const MomentumKernels<3>& momentumKernels<3>();

}  // namespace caldera
