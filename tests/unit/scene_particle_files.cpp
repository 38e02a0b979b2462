// Particle files (bodies of shape `file`), read strictly when the scene is loaded: every bad value,
// unknown column or out-of-range number is an InputError naming the file, the line and the column;
// a good file seeds the particles it lists, with the volume dx^D / particles_per_cell by default and
// its temperatures without a body temperature. Paths are relative to the scene file's folder, once.
#include <gtest/gtest.h>
#include <petscsys.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "particles/seeding.hpp"
#include "scene/scene.hpp"

using namespace caldera;
namespace fs = std::filesystem;

namespace {

struct Folder {
  fs::path dir = fs::temp_directory_path() / ("caldera_particle_files_" + std::to_string(::getpid()));
  Folder() { fs::create_directories(dir); }
  ~Folder() { fs::remove_all(dir); }
};

// A scene with one file body reading `csv` (written to parts.csv beside it); returns the scene path.
std::string write(const Folder& f, const std::string& csv, int dimension = 2, const std::string& effects = "mechanics",
                  const std::string& body = "") {
  std::ofstream(f.dir / "parts.csv") << csv;
  const std::string box = dimension == 2 ? "{lower: [0, 0], upper: [1, 1], dx: 0.1}"
                                         : "{lower: [0, 0, 0], upper: [1, 1, 1], dx: 0.1}";
  std::ofstream(f.dir / "scene.yaml")
      << "dimension: " << dimension << "\ndomain: " << box << "\ntime: {end: 1}\neffects: [" << effects << "]\n"
      << "materials: [{name: m, model: neo_hookean, density: 2, mu: 1, lambda: 1, specific_heat: 1, "
         "conductivity: 1}]\n"
      << "bodies: [{shape: file, path: parts.csv, material: m" << body << "}]\n";
  return (f.dir / "scene.yaml").string();
}

// The message of the InputError loadScene throws ("" when it accepts the scene).
std::string refusal(const std::string& scene) {
  try {
    loadScene(scene);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expectRefused(const std::string& scene, const std::string& where, std::initializer_list<const char*> also) {
  const std::string msg = refusal(scene);
  ASSERT_FALSE(msg.empty()) << "accepted: " << where;
  EXPECT_NE(msg.find(where), std::string::npos) << msg << "\nexpected: " << where;
  for (const char* text : also) EXPECT_NE(msg.find(text), std::string::npos) << msg << "\nmissing: " << text;
}

TEST(ParticleFiles, ValuesAreParsedStrictly) {
  Folder f;
  const std::string csv = (f.dir / "parts.csv").string();
  expectRefused(write(f, "x,y,vx,vy\n0.5,0.5,0,0\n0.5,0.5,nan,0\n"), csv + ":3:", {"column vx", "'nan'"});
  expectRefused(write(f, "x,y,vx,vy\n0.5,0.5,inf,0\n"), csv + ":2:", {"column vx", "'inf'"});
  expectRefused(write(f, "x,y\n0.5,0.05abc\n"), csv + ":2:", {"column y", "'0.05abc'"});
  expectRefused(write(f, "x,y\n0.5,\n"), csv + ":2:", {"column y"});
  expectRefused(write(f, "x,y\n0.5,0.5,0.5\n"), csv + ":2:", {"expected 2 values, found 3"});
  EXPECT_EQ(refusal(write(f, "x,y\n 0.5 , +0.25e0\n1e-1,0.5\r\n")), "") << "spaces, a sign, an exponent, CRLF";
}

TEST(ParticleFiles, UnknownColumnsAreErrorsNamingTheAllowedOnes) {
  Folder f;
  const std::string csv = (f.dir / "parts.csv").string();
  expectRefused(write(f, "x,y,temprature\n0.5,0.5,300\n", 2, "heat", ", temperature: 300"), csv + ":1:",
                {"column 'temprature'", "did you mean 'temperature'",
                 "allowed columns: x, y, vx, vy, temperature, mass, volume"});
  expectRefused(write(f, "x,y,z\n0.5,0.5,0.5\n"), csv + ":1:", {"column 'z'", "allowed columns: x, y, vx"});
  expectRefused(write(f, "x,y,x\n0.5,0.5,0.5\n"), csv + ":1:", {"column 'x'", "twice"});
  expectRefused(write(f, "x,vx,vy\n0.5,0,0\n"), csv + ":1:", {"missing column 'y'"});
  expectRefused(write(f, "x,y,vx\n0.5,0.5,0\n"), csv + ":1:", {"vy"});
  expectRefused(write(f, "x,y,temperature\n0.5,0.5,300\n"), "bodies[0].path", {"temperature column", "heat"});
}

TEST(ParticleFiles, RangesAreCheckedWithFileAndLine) {
  Folder f;
  const std::string csv = (f.dir / "parts.csv").string();
  expectRefused(write(f, "x,y,temperature\n0.5,0.5,300\n0.5,0.5,-1\n", 2, "heat"), csv + ":3:",
                {"column temperature", ">= 0", "-1"});
  expectRefused(write(f, "x,y,mass\n0.5,0.5,-1\n"), csv + ":2:", {"column mass", "> 0"});
  expectRefused(write(f, "x,y,volume\n0.5,0.5,0\n"), csv + ":2:", {"column volume", "> 0"});
  expectRefused(write(f, "x,y\n0.5,1.5\n"), csv + ":2:", {"outside the domain"});
}

TEST(ParticleFiles, AnEmptyFileIsAnError) {
  Folder f;
  const std::string csv = (f.dir / "parts.csv").string();
  expectRefused(write(f, ""), csv, {"empty"});
  expectRefused(write(f, "x,y\n"), csv, {"no particles"});
}

TEST(ParticleFiles, BodyKeysTheFileOverridesAreErrors) {
  Folder f;
  expectRefused(write(f, "x,y,temperature\n0.5,0.5,300\n", 2, "heat", ", temperature: 300"), "bodies[0].temperature",
                {"temperature column"});
  expectRefused(write(f, "x,y,vx,vy\n0.5,0.5,0,0\n", 2, "mechanics", ", velocity: [1, 0]"), "bodies[0].velocity",
                {"velocity columns"});
  expectRefused(write(f, "x,y,volume\n0.5,0.5,0.1\n", 2, "mechanics", ", particles_per_cell: 4"),
                "bodies[0].particles_per_cell", {"volume column"});
  expectRefused(write(f, "x,y\n0.5,0.5\n", 2, "heat"), "bodies[0].temperature: missing", {"temperature column"});
}

template <int D>
Particles<D> seed(const Scene& s, FieldId* temperature = nullptr) {
  Particles<D> P;
  std::optional<FieldId> T;
  if (s.has(Effect::Heat)) T = P.add("temperature", 1, FieldKind::Real, "K");
  if (temperature) *temperature = T.value_or(-1);
  seedBodies<D>(PETSC_COMM_WORLD, s, P, T);
  return P;
}

TEST(ParticleFiles, DefaultVolumeIsACellOverParticlesPerCell) {
  Folder f;
  const double cell = std::pow(0.1, 3);
  {
    const Particles<3> P = seed<3>(loadScene(write(f, "x,y,z\n0.5,0.5,0.5\n0.25,0.5,0.5\n", 3)));
    ASSERT_EQ(P.size(), 2u);
    EXPECT_DOUBLE_EQ(P.data(P.volume0)[0], cell / 8) << "the default 2^3 particles per cell";
    EXPECT_DOUBLE_EQ(P.data(P.mass)[0], 2 * cell / 8) << "density x volume";
  }
  {
    const Scene s = loadScene(write(f, "x,y,z,mass\n0.5,0.5,0.5,7\n", 3, "mechanics", ", particles_per_cell: 27"));
    const Particles<3> P = seed<3>(s);
    ASSERT_EQ(P.size(), 1u);
    EXPECT_DOUBLE_EQ(P.data(P.volume0)[0], cell / 27);
    EXPECT_DOUBLE_EQ(P.data(P.mass)[0], 7) << "the file's mass";
  }
}

TEST(ParticleFiles, FileTemperaturesNeedNoBodyTemperature) {
  Folder f;
  FieldId T = -1;
  const Particles<2> P = seed<2>(loadScene(write(f, "x,y,temperature\n0.5,0.5,300\n0.2,0.5,0\n", 2, "heat")), &T);
  ASSERT_EQ(P.size(), 2u);
  EXPECT_EQ(P.data(T)[0], 300);
  EXPECT_EQ(P.data(T)[1], 0);
}

TEST(ParticleFiles, RelativePathIsJoinedToTheSceneFolderOnce) {
  Folder f;
  fs::create_directories(f.dir / "a");
  std::ofstream(f.dir / "a" / "parts.csv") << "x,y\n0.5,0.5\n0.3,0.5\n0.2,0.5\n";
  std::ofstream(f.dir / "a" / "scene.yaml")
      << "dimension: 2\ndomain: {lower: [0, 0], upper: [1, 1], dx: 0.1}\ntime: {end: 1}\neffects: [mechanics]\n"
         "materials: [{name: m, model: neo_hookean, density: 2, mu: 1, lambda: 1}]\n"
         "bodies: [{shape: file, path: parts.csv, material: m}]\n";
  const fs::path before = fs::current_path();
  fs::current_path(f.dir);  // as in `caldera run a/scene.yaml` from the folder above
  std::size_t n = 0;
  EXPECT_NO_THROW(n = seed<2>(loadScene("a/scene.yaml")).size());
  fs::current_path(before);
  EXPECT_EQ(n, 3u);
}

}  // namespace
