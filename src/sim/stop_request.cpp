#include "sim/stop_request.hpp"

#include "core/stop_flag.hpp"

#include <csignal>

namespace caldera {
namespace {
extern "C" void onStopSignal(int) { stopFlag() = 1; }

void handle(int sig, void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // no SA_RESETHAND: a second signal only sets the flag again
  sigaction(sig, &sa, nullptr);
}
}  // namespace

void installStopHandlers() {
  handle(SIGTERM, onStopSignal);
  handle(SIGINT, onStopSignal);
  // Past the file-size limit (ulimit -f) a write then fails with EFBIG, which the writers report
  // like a full disk, instead of SIGXFSZ killing the rank.
  handle(SIGXFSZ, SIG_IGN);
}

bool stopRequested() { return stopFlag() != 0; }

}  // namespace caldera
