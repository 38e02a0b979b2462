// A restart's scene against the scene its checkpoint was written for, key by key: what may change
// (the end time, frames, output, solver settings, walls...) and what the saved state forbids
// (docs/output.md, "Restart with a changed scene").
#pragma once
#include <string>
#include <vector>

namespace caldera {

struct SceneChange {
  std::string key;            // "time.end", "materials[0].density", "bodies[1]" (added or removed)
  std::string before, after;  // as written; "(not given)" when absent
  std::string refusal;        // empty: the saved state allows it; else why it cannot change
};

// Every key whose value differs between the two YAML texts (comments, layout, key order and the
// spelling of a number do not count: 0.8 and 8.0e-1 are the same), in the order of the keys.
// Throws InputError when either text is not YAML.
std::vector<SceneChange> sceneChanges(const std::string& saved, const std::string& current);

}  // namespace caldera
