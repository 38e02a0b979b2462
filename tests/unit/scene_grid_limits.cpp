// The lattice limits (scene/grid_limits.hpp) are checked when a scene is read, with no allocation:
// a block size that is not a power of two or does not cover the kernel's reach, a 3D domain of more
// than 2^21 blocks per axis (block keys would collide), more than 2^30 cells along an axis (int
// node indices), coordinates beyond 2^32 dx from the origin, and more than 2^62 lattice nodes are
// each an InputError naming file:line and the domain key, with the allowed values.
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "scene/scene.hpp"

using namespace caldera;

namespace {

std::string scene2d(const std::string& domain, const std::string& kernel = "quadratic",
                    const std::string& body = "{shape: box, lower: [0, 0], upper: [0.5, 0.5], material: m}") {
  return "dimension: 2\ndomain: " + domain + "\nkernel: " + kernel +
         "\ntime: {end: 1}\neffects: [mechanics]\n"
         "materials: [{name: m, model: fixed_corotated, density: 1, mu: 1, lambda: 1}]\n"
         "bodies: [" + body + "]\n";
}

std::string scene3d(const std::string& domain) {
  return "dimension: 3\ndomain: " + domain +
         "\ntime: {end: 1}\neffects: [mechanics]\n"
         "materials: [{name: m, model: fixed_corotated, density: 1, mu: 1, lambda: 1}]\n"
         "bodies: [{shape: box, lower: [0, 0, 0], upper: [0.5, 0.5, 0.5], material: m}]\n";
}

// The message starts with where and contains each of `also`.
void expectRefused(const std::string& yaml, const std::string& where, const std::vector<std::string>& also) {
  SCOPED_TRACE(yaml);
  try {
    parseScene(yaml, "t.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(where, 0), 0u) << msg;
    for (const auto& text : also) EXPECT_NE(msg.find(text), std::string::npos) << msg << "\nmissing: " << text;
  }
}

std::string domain(int blockSize) {
  return "{lower: [0, 0], upper: [1, 1], dx: 0.1, block_size: " + std::to_string(blockSize) + "}";
}

TEST(SceneGridLimits, BlockSizeIsAPowerOfTwoCoveringTheKernel) {
  for (int b : {1, 3, 5, 6, 12, 48})
    expectRefused(scene2d(domain(b)), "t.yaml:2: domain.block_size",
                  {"power of two", "quadratic", "allowed: 2 4 8 16 32 64", "got " + std::to_string(b)});
  for (int b : {2, 4, 8, 16, 32, 64}) EXPECT_NO_THROW(parseScene(scene2d(domain(b)), "t.yaml")) << b;
  expectRefused(scene2d(domain(2), "cubic"), "t.yaml:2: domain.block_size", {"cubic", "allowed: 4 8 16 32 64"});
  EXPECT_NO_THROW(parseScene(scene2d(domain(4), "cubic"), "t.yaml"));
  EXPECT_NO_THROW(parseScene(scene2d(domain(1), "linear"), "t.yaml"));
}

TEST(SceneGridLimits, BlockKeysFitTheirBits) {
  // 1e7 cells along x: 2.5e6 blocks of 4 > 2^21; with blocks of 8, 1.25e6 fit.
  expectRefused(scene3d("{lower: [0, 0, 0], upper: [100000, 1, 1], dx: 0.01}"), "t.yaml:2: domain.upper",
                {"along x", "2^21 blocks in a 3D block key", "at most 8388607 cells"});
  EXPECT_NO_THROW(parseScene(scene3d("{lower: [0, 0, 0], upper: [100000, 1, 1], dx: 0.01, block_size: 8}"), "t.yaml"));
}

TEST(SceneGridLimits, NodeIndicesFitAnInt) {
  // 2.2e9 cells along x in 2D (the 2D key would hold them; int node indices do not).
  expectRefused(scene2d("{lower: [0, 0], upper: [22000000, 1], dx: 0.01}"), "t.yaml:2: domain.upper",
                {"along x", "2^30 cells"});
}

TEST(SceneGridLimits, CoordinatesResolvePositions) {
  expectRefused(scene2d("{lower: [1.0e12, 0], upper: [1.000000000001e12, 1], dx: 0.01}", "quadratic",
                        "{shape: box, lower: [1.0e12, 0], upper: [1.0000000000005e12, 0.5], material: m}"),
                "t.yaml:2: domain.upper", {"along x", "2^32 cells", "move the domain towards the origin"});
}

TEST(SceneGridLimits, GlobalNodeNumbersFit64Bits) {
  // 1e8 cells per axis in blocks of 64 fit the keys, but 1e24 nodes do not fit 2^62.
  expectRefused(scene3d("{lower: [0, 0, 0], upper: [1000000, 1000000, 1000000], dx: 0.01, block_size: 64}"),
                "t.yaml:2: domain.dx", {"2^62"});
}

}  // namespace
