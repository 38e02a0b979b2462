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
  // Past the file-size limit (ulimit -f) a write then fails with EFBIG, which the writers report
  // like a full disk, instead of SIGXFSZ killing the rank.
  std::signal(SIGXFSZ, SIG_IGN);
}

bool stopRequested() { return requested != 0; }

}  // namespace caldera
