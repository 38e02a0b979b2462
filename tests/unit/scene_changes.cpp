// A restart compares its scene with the checkpoint's key by key: layout, comments, key order and a
// number's spelling are no change; each changed key is named with both values, and the keys the
// saved state forbids carry the reason.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "scene/scene_changes.hpp"

using namespace caldera;

namespace {

const char* kSaved = R"(# a column
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.01}
time: {end: 0.8, frames: 8}
effects: [mechanics, gravity]
materials: [{name: sand, model: stvk_hencky, density: 1600, mu: 1e6, lambda: 1e6}]
bodies: [{shape: box, lower: [0.1, 0.1], upper: [0.2, 0.3], material: sand}]
output: {directory: out}
)";

const SceneChange* find(const std::vector<SceneChange>& changes, const std::string& key) {
  for (const SceneChange& c : changes)
    if (c.key == key) return &c;
  return nullptr;
}

}  // namespace

TEST(SceneChanges, LayoutCommentsOrderAndNumberSpellingAreNoChange) {
  const char* same = R"(dimension: 2
effects: [gravity, mechanics]   # a set: the order does not matter
time:
  frames: 8
  end: 8.0e-1
domain: {lower: [0.0, 0], upper: [1, 1.0], dx: 1e-2}
materials:
  - {name: sand, model: stvk_hencky, density: 1600, mu: 1.0e6, lambda: 1000000}
bodies: [{shape: box, lower: [0.1, 0.1], upper: [0.2, 0.3], material: sand}]
output: {directory: out}
)";
  EXPECT_TRUE(sceneChanges(kSaved, same).empty());
}

TEST(SceneChanges, EachChangedKeyIsNamedWithBothValues) {
  std::string next = kSaved;
  next.replace(next.find("end: 0.8, frames: 8"), 19, "end: 1.0, frames: 10, cfl: 0.3");
  const auto changes = sceneChanges(kSaved, next);
  ASSERT_EQ(changes.size(), 3u);
  const SceneChange* end = find(changes, "time.end");
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->before, "0.8");
  EXPECT_EQ(end->after, "1.0");
  EXPECT_TRUE(end->refusal.empty());
  const SceneChange* cfl = find(changes, "time.cfl");
  ASSERT_NE(cfl, nullptr);
  EXPECT_EQ(cfl->before, "(not given)");
  EXPECT_TRUE(cfl->refusal.empty());
}

TEST(SceneChanges, KeysTheStateForbidsCarryTheReason) {
  std::string next = kSaved;
  next.replace(next.find("dx: 0.01"), 8, "dx: 0.005");
  next.replace(next.find("density: 1600"), 13, "density: 2000");
  next.replace(next.find("[mechanics, gravity]"), 20, "[mechanics]");
  next += "bodies: [{shape: box, lower: [0.1, 0.1], upper: [0.2, 0.3], material: sand},\n"
          "         {shape: box, lower: [0.5, 0.1], upper: [0.6, 0.3], material: sand}]\n";
  next.erase(next.find("bodies: [{shape: box, lower: [0.1, 0.1], upper: [0.2, 0.3], material: sand}]\n"), 79);
  const auto changes = sceneChanges(kSaved, next);
  for (const char* key : {"domain.dx", "materials[0].density", "effects", "bodies[1].shape", "bodies[1].lower"}) {
    const SceneChange* c = find(changes, key);
    ASSERT_NE(c, nullptr) << key;
    EXPECT_FALSE(c->refusal.empty()) << key;
  }
  EXPECT_NE(find(changes, "domain.dx")->refusal.find("grid"), std::string::npos);
  EXPECT_EQ(find(changes, "bodies[1].shape")->before, "(not given)");
}

TEST(SceneChanges, RemovedKeysAreChangesToo) {
  std::string next = kSaved;
  next.erase(next.find("output: {directory: out}\n"));
  const auto changes = sceneChanges(kSaved, next);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].key, "output.directory");
  EXPECT_EQ(changes[0].after, "(not given)");
  EXPECT_TRUE(changes[0].refusal.empty());
}

TEST(SceneChanges, TextThatIsNotYamlIsAnInputError) {
  EXPECT_THROW(sceneChanges(kSaved, "time: {end: [1"), InputError);
}
