#include "sim/stop_request.hpp"

#include <csignal>

namespace caldera {
namespace {
volatile std::sig_atomic_t requested = 0;
extern "C" void onStopSignal(int) { requested = 1; }
}  // namespace

void installStopHandlers() {
  std::signal(SIGTERM, onStopSignal);
  std::signal(SIGINT, onStopSignal);
}

bool stopRequested() { return requested != 0; }

}  // namespace caldera
