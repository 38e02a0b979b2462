// Keeps the SIGTERM and SIGINT handlers across a library call that replaces them. METIS (its
// GKlib) traps SIGTERM for each call with SysV signal() and puts the previous handler back the
// same way, i.e. with SA_RESETHAND: the stop handler would then fire once and a second SIGTERM
// would kill the rank (exit 143, no checkpoint). The guard holds both signals for the call (one
// that arrives waits and reaches the stop handler afterwards) and restores their actions exactly.
#pragma once
#include <pthread.h>
#include <signal.h>

namespace caldera {

class StopSignalGuard {
 public:
  StopSignalGuard() {
    sigemptyset(&held_);
    sigaddset(&held_, SIGTERM);
    sigaddset(&held_, SIGINT);
    pthread_sigmask(SIG_BLOCK, &held_, &mask_);
    sigaction(SIGTERM, nullptr, &term_);
    sigaction(SIGINT, nullptr, &interrupt_);
  }
  ~StopSignalGuard() {
    sigaction(SIGTERM, &term_, nullptr);
    sigaction(SIGINT, &interrupt_, nullptr);
    pthread_sigmask(SIG_SETMASK, &mask_, nullptr);
  }
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;

 private:
  sigset_t held_, mask_;
  struct sigaction term_, interrupt_;
};

}  // namespace caldera
