#include "sim/continuation.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace caldera {

std::string Continuation::describe() const {
  if (!text_changed) return "";
  if (accepted.empty()) return "the scene file changed since the checkpoint, but no key did";
  std::string s = "the scene changed since the checkpoint:";
  for (const SceneChange& c : accepted) s += " " + c.key + " " + c.before + " -> " + c.after + ";";
  s.back() = ' ';
  return s + "(accepted)";
}

Continuation continuation(const std::string& checkpoint, const SavedScene& saved, const CheckpointState& state,
                          const Scene& scene) {
  const std::string where = "checkpoint " + checkpoint + ": ";
  Continuation k;
  const std::string hash = hashScene(scene.text);
  if (!saved.text) {  // written before checkpoints kept their scene: only the same file continues it
    if (saved.hash != hash)
      throw InputError(where + "written for a different scene (checkpoint scene hash " + saved.hash +
                       ", this scene's hash " + hash + "); it predates checkpoints that keep their scene, so "
                       "only the unchanged scene file can continue it");
    return k;
  }
  k.text_changed = *saved.text != scene.text;
  if (!k.text_changed) return k;
  std::ostringstream refused;
  bool timing = false;
  for (SceneChange& c : sceneChanges(*saved.text, scene.text)) {
    if (!c.refusal.empty())
      refused << "\n  " << c.key << ": " << c.before << " -> " << c.after << ": " << c.refusal;
    else
      k.accepted.push_back(c);
    timing |= c.key == "time.end" || c.key == "time.frames";
  }
  if (refused.tellp() > 0)
    throw InputError(where + scene.file + " changed in keys the saved state cannot follow:" + refused.str() +
                     "\n(a restart may change the end time, frames, output, checkpoints, time step limits, solver "
                     "settings, walls and gravity; for the others, start a new run)");
  if (!timing) return k;
  // The frames written so far stay, numbered and timed as they were: the frames go on at the same
  // spacing, to a later end.
  Scene before;
  try {
    before = parseScene(*saved.text, scene.file);
  } catch (const InputError& e) {
    throw InputError(where + "the scene it was written for no longer reads (" + e.what() + ")");
  }
  const double spacing = before.end_time / before.frames, next = scene.end_time / scene.frames;
  std::ostringstream os;
  os << where;
  if (std::abs(next - spacing) > 1e-9 * spacing) {
    const double frames = scene.end_time / spacing;
    os << "time.end/time.frames: the frames would come every " << next << " s; the checkpoint's run wrote one every "
       << spacing << " s, and a restart goes on at that spacing (time.frames " << std::llround(frames)
       << " with time.end " << scene.end_time;
    if (std::abs(frames - std::round(frames)) > 1e-6) os << ", a whole number of frames";
    os << ")";
    throw InputError(os.str());
  }
  if (scene.end_time <= state.time * (1 + 1e-12)) {
    os << "time.end " << scene.end_time << " s is not after the checkpoint's time " << state.time << " s";
    throw InputError(os.str());
  }
  return k;
}

}  // namespace caldera
