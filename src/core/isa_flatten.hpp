// For the kernel files (*.isa.cpp): Flat<&f>::call is f with everything it calls inlined, compiled
// with the file's instruction set. Include it inside namespace caldera::CALDERA_ISA_NS only, so that
// each level's Flat is its own symbol (tests/isa_symbols.sh).
template <auto f, class Signature = decltype(f)>
struct Flat;
template <auto f, class R, class... A>
struct Flat<f, R (*)(A...)> {
  __attribute__((flatten)) static R call(A... a) { return f(static_cast<A>(a)...); }
};
