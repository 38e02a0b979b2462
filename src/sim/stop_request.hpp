// SIGTERM and SIGINT ask the run to stop: the current step finishes, a checkpoint is written and
// the program exits with code 4 (kExitStopped). The handler only sets a flag; the ranks agree on it
// once per step. SIGXFSZ is ignored, so that a file-size limit fails a write (EFBIG) instead.
#pragma once

namespace caldera {

void installStopHandlers();
bool stopRequested();  // this rank's flag (Simulation::run reduces it over the ranks)

}  // namespace caldera
