// The stop request that SIGTERM and SIGINT raise (sim/stop_request.cpp installs the handlers),
// here so that the set-up's long loops below sim/ (seeding) can honour it too.
#pragma once
#include <csignal>
#include <stdexcept>

namespace caldera {

inline volatile std::sig_atomic_t& stopFlag() {
  static volatile std::sig_atomic_t requested = 0;  // constant-initialised: safe in a handler
  return requested;
}

// A stop signal during set-up, before anything was written (exit code 4, nothing to restart from).
struct StoppedDuringSetup : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace caldera
