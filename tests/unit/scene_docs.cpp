// docs/scene.md is the reference of the format: it must name every key and allowed value the parser
// knows, and its complete example must be a valid scene.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "scene/scene.hpp"

using namespace caldera;

namespace {

std::string readDocs() {
  std::ifstream in(std::string(CALDERA_SOURCE_DIR) + "/docs/scene.md");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SceneDocs, NameEveryKeyAndAllowedValue) {
  const std::string docs = readDocs();
  ASSERT_FALSE(docs.empty());
  for (const auto& [section, keys] : sceneSchema().keys)
    for (const auto& key : keys)
      EXPECT_NE(docs.find("`" + key + "`"), std::string::npos) << "key " << key << " of '" << section << "'";
  for (const auto& [key, values] : sceneSchema().choices)
    for (const auto& value : values)
      EXPECT_NE(docs.find("`" + value + "`"), std::string::npos) << "value " << value << " of " << key;
}

TEST(SceneDocs, CompleteExampleIsValid) {
  const std::string docs = readDocs();
  const auto heading = docs.find("## A complete example");
  ASSERT_NE(heading, std::string::npos);
  const auto begin = docs.find("```yaml\n", heading) + 8;
  const auto end = docs.find("```", begin);
  const Scene s = parseScene(docs.substr(begin, end - begin), "docs/scene.md");
  EXPECT_EQ(s.effects.size(), effectNames().size());
  EXPECT_EQ(s.bodies.size(), 2u);
  EXPECT_EQ(s.bodies[1].material_index, 1);
}

}  // namespace
