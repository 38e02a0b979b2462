// caldera-point path at its limits: numbers in a --table are read as strictly as scene files
// ("1.5abc" and "1..0" are refused on the first line too, where a header of names is skipped),
// and --max-strain is limited to what the model's end state represents (1e308 is refused, the
// limit itself runs to a finite state).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/strict_number.hpp"
#include "material/point_path.hpp"

using namespace caldera;

namespace {

void expectBadTable(const std::string& text, const std::string& says) {
  std::istringstream in(text);
  try {
    readDeformationTable(in, 2, "t.csv");
    ADD_FAILURE() << "accepted " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(MaterialPointLimits, StrictNumbers) {
  for (const char* good : {"1", "-0.5", "+2.", ".5", "2.5e-3", " 1E+4 ", "0"}) EXPECT_TRUE(strictNumber(good)) << good;
  for (const char* bad : {"1.5abc", "1..0", "", "abc", "inf", "nan", "0x10", "1e", "1e999", ".", "-", "1,0", "1 2"})
    EXPECT_FALSE(strictNumber(bad)) << bad;
}

TEST(MaterialPointLimits, TableNumbersAreStrictOnTheFirstLineToo) {
  expectBadTable("1.5abc,0,0,1\n", "t.csv:1: '1.5abc' is not a number");
  expectBadTable("1..0,0,0,1\n", "t.csv:1: '1..0' is not a number");
  expectBadTable("F00,F01,F10,F11\n1,0,0,1abc\n", "t.csv:2: '1abc' is not a number");
  expectBadTable("F00,F01,F10,F11\n1,0,0,inf\n", "t.csv:2: 'inf' is not a number");
  std::istringstream header("F00,F01,F10,F11\n1,0.1,0,1\n");
  EXPECT_EQ(readDeformationTable(header, 2, "t.csv").size(), 1u);
}

PathOptions path(PathKind kind, double strain) {
  PathOptions o;
  o.elasticity = {Model::Quartic, 1e5, 1e5};
  o.yield = DruckerPrager::fromFrictionAngle(30, FrictionMatch::Compression);
  o.dim = 2;
  o.path = kind;
  o.max_strain = strain;
  o.steps = 10;
  return o;
}

TEST(MaterialPointLimits, MaxStrainIsWhatTheModelRepresents) {
  for (PathKind kind : {PathKind::Uniaxial, PathKind::Shear}) {
    for (double e : {1e308, -1e308, 1e200}) {
      try {
        runPath(path(kind, e));
        ADD_FAILURE() << "ran to strain " << e;
      } catch (const InputError& err) {
        EXPECT_NE(std::string(err.what()).find("--max-strain"), std::string::npos) << err.what();
        EXPECT_NE(std::string(err.what()).find("|strain| <= "), std::string::npos) << err.what();
      }
    }
  }
  EXPECT_EQ(maxPathStrain(PathKind::Uniaxial), 300);
  EXPECT_NEAR(maxPathStrain(PathKind::Shear), 2 * std::sinh(300.0), 1e116);
  // Just inside the limit the end state is finite.
  for (PathKind kind : {PathKind::Uniaxial, PathKind::Shear}) {
    const auto rec = runPath(path(kind, 0.999 * maxPathStrain(kind)));
    for (double v : rec.back().F) EXPECT_TRUE(std::isfinite(v));
    for (double v : rec.back().tau) EXPECT_TRUE(std::isfinite(v));
  }
}

}  // namespace
