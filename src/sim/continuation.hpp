// Whether a scene may continue a checkpoint: the checkpoint keeps the scene it was written for, and
// a restart compares the two key by key (docs/output.md, "Restart with a changed scene").
#pragma once
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"
#include "scene/scene_changes.hpp"

#include <string>
#include <vector>

namespace caldera {

struct Continuation {
  std::vector<SceneChange> accepted;  // keys that changed and may
  bool text_changed = false;          // the file differs (perhaps in comments or layout only)
  std::string describe() const;       // one line for the console; empty when nothing changed
};

// Throws InputError naming the checkpoint, every key the saved state forbids to change (with why),
// a frame spacing other than the saved run's, and an end time not after the checkpoint's time.
Continuation continuation(const std::string& checkpoint, const SavedScene& saved, const CheckpointState& state,
                          const Scene& scene);

}  // namespace caldera
