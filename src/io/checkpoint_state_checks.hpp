// The scalars of a checkpoint (time, step, dt, frame and the heat state) checked against what a run
// of its scene can have written, so that a damaged or edited checkpoint is refused at restart
// instead of running on at t = nan or skipping every frame.
#pragma once
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"

#include <string>

namespace caldera {

// Throws InputError naming the path, the attribute (/time, /heat/heat_lag, ...), its value and the
// allowed range: time in [0, time.end], frame in [0, time.frames] and consistent with time (the
// frame is complete, the next one is not), step in [0, what dt_min allows for the time], dt in
// [0, 1.001 dt_max], and the heat state finite and
// non-negative (lag <= time, lag steps <= step, nodal temperatures > 0). Not collective: every
// rank reads the same scalars.
void checkCheckpointState(const std::string& path, const CheckpointState& state, const Scene& scene);

}  // namespace caldera
