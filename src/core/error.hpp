// Two kinds of failure. InputError: the user's input is wrong (exit code 2, nothing written).
// NumericalError: the run went bad (NaN, a solver that did not converge); it stops with a diagnostic.
#pragma once
#include <stdexcept>
#include <string>

namespace caldera {

// The destructors are defined in error.cpp, so that the vtables are emitted there only, not in
// every file (the kernel files of another instruction set must not provide them: core/isa.hpp).
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
  ~InputError() override;
};

struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
  ~NumericalError() override;
};

// Exit codes of the command-line tools (documented in README.md).
// kExitStopped: a signal (SIGTERM, SIGINT) stopped the run after writing its checkpoint.
enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitNumerical = 3, kExitStopped = 4 };

}  // namespace caldera
