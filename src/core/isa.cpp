#include "core/isa.hpp"

#include "core/error.hpp"

#include <cstdlib>
#include <string>

namespace caldera {

const char* isaName(Isa isa) {
  switch (isa) {
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
    case Isa::Native: return "native";
    default: return "default";
  }
}

Isa hostIsa() {
#ifdef CALDERA_NATIVE_BUILD
  return Isa::Native;
#else
  // The levels the kernel files are compiled for (x86-64-v4 and -v3, see CMakeLists.txt).
  if (__builtin_cpu_supports("x86-64-v4")) return Isa::Avx512;
  if (__builtin_cpu_supports("x86-64-v3")) return Isa::Avx2;
  return Isa::Default;
#endif
}

namespace {
Isa chooseIsa() {
  const Isa host = hostIsa();
  const char* asked = std::getenv("CALDERA_ISA");
  if (!asked || !*asked) return host;
  const std::string a = asked;
  for (Isa isa : {Isa::Default, Isa::Avx2, Isa::Avx512, Isa::Native})
    if (a == isaName(isa)) {
      const bool runs = host == Isa::Native ? isa == Isa::Native
                                            : isa != Isa::Native && static_cast<int>(isa) <= static_cast<int>(host);
      if (!runs)
        throw InputError("CALDERA_ISA=" + a + ": this " + (host == Isa::Native ? "native build" : "CPU") +
                         " runs at most '" + isaName(host) + "'");
      return isa;
    }
  throw InputError("CALDERA_ISA=" + a + ": allowed are default, avx2, avx512 (portable build) or native");
}
}  // namespace

Isa activeIsa() {
  static const Isa isa = chooseIsa();
  return isa;
}

}  // namespace caldera
