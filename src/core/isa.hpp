// The vector instruction set the hot kernels run with. The portable build compiles each kernel
// file (*.isa.cpp) once per level below and picks one at run time, once, from the CPU
// (__builtin_cpu_supports); CALDERA_ISA=default|avx2|avx512 in the environment asks for a
// narrower one (comparisons, tests). A native build (CALDERA_NATIVE=ON) has one level, "native".
#pragma once

namespace caldera {

enum class Isa { Default, Avx2, Avx512, Native };

const char* isaName(Isa isa);
// The widest level this binary has and this CPU runs.
Isa hostIsa();
// The level the kernels use: hostIsa() or what CALDERA_ISA asks for (InputError when this CPU or
// build cannot run it). Read once per process.
Isa activeIsa();

}  // namespace caldera
