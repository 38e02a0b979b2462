// For the kernel files (*.isa.cpp): Flat<&f>::call is f with everything it calls inlined, compiled
// with the file's instruction set. Include it inside namespace caldera::CALDERA_ISA_NS only, so that
// each level's Flat is its own symbol (tests/isa_symbols.sh).
//
// The sanitizer build compiles one level (scripts/build.sh), so no levels' symbols need keeping
// apart, and under ASan a flattened momentum_kernels.isa.cpp is a 10 GB, 25-minute compile: there
// CALDERA_FLATTEN is nothing.
#ifndef CALDERA_FLATTEN
#ifdef CALDERA_SANITIZE_BUILD
#define CALDERA_FLATTEN
#else
#define CALDERA_FLATTEN __attribute__((flatten))
#endif
#endif
template <auto f, class Signature = decltype(f)>
struct Flat;
template <auto f, class R, class... A>
struct Flat<f, R (*)(A...)> {
  CALDERA_FLATTEN static R call(A... a) { return f(static_cast<A>(a)...); }
};
