// Particles: a name already held is the same field only with its components and kind (an effect
// that means another field by the same name is refused); integer fields hold exact integers; a
// field read as another kind or size is refused.
#include <gtest/gtest.h>

#include "particles/particles.hpp"

#include <cstdint>
#include <stdexcept>
#include <vector>

using namespace caldera;

TEST(ParticleFields, TheSameFieldTwiceIsOneField) {
  Particles<3> P;
  P.resize(5);
  const FieldId t = P.add("temperature", 1, FieldKind::Real, "K");
  P.data(t)[4] = 300;
  EXPECT_EQ(P.add("temperature", 1, FieldKind::Real, "K"), t);
  EXPECT_EQ(P.data(t)[4], 300);  // not re-initialised
  EXPECT_EQ(P.add("position", 3, FieldKind::Real, "m"), P.x);
}

TEST(ParticleFields, AnotherSizeOrKindUnderAHeldNameIsRefused) {
  Particles<2> P;
  const FieldId t = P.add("temperature", 1, FieldKind::Real, "K");
  EXPECT_THROW(P.add("temperature", 2, FieldKind::Real, "K"), std::logic_error);
  EXPECT_THROW(P.add("temperature", 1, FieldKind::Integer, "K"), std::logic_error);
  EXPECT_THROW(P.add("position", 3, FieldKind::Real, "m"), std::logic_error);  // 2D positions have 2
  try {
    P.add("id", 1, FieldKind::Real, "1");
    ADD_FAILURE() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("particle field id"), std::string::npos) << e.what();
  }
  EXPECT_EQ(P.fields().size(), static_cast<std::size_t>(t + 1));  // nothing was added
}

// Integer fields hold integers: an id beyond 2^53 survives sorting, compaction and packing, which a
// double would have rounded (2^53 + 1 is not a double).
TEST(ParticleFields, IntegerFieldsHoldExactIntegers) {
  Particles<2> P;
  P.resize(3);
  const std::int64_t big = (std::int64_t{1} << 53) + 1;
  std::int64_t* id = P.integers(P.id);
  id[0] = big + 2, id[1] = big, id[2] = big + 4;
  P.data(P.mass)[1] = 7;
  P.permute({1, 0, 2});
  EXPECT_EQ(P.integers(P.id)[0], big);
  EXPECT_EQ(P.data(P.mass)[0], 7);
  P.compact({1, 0, 1});
  ASSERT_EQ(P.size(), 2u);
  EXPECT_EQ(P.integers(P.id)[1], big + 4);
  std::vector<PackedWord> packed;
  P.pack({1, 0}, packed);
  ASSERT_EQ(packed.size(), 2u * P.wordsPerParticle());
  Particles<2> Q;
  Q.append(packed.data(), 2);
  EXPECT_EQ(Q.integers(Q.id)[0], big + 4);
  EXPECT_EQ(Q.integers(Q.id)[1], big);
  EXPECT_EQ(Q.data(Q.mass)[1], 7);
  EXPECT_EQ(Q.field(Q.id).number(0), double(big + 4));
}

// A field read as what it does not hold is a bug found at once, not garbage read.
TEST(ParticleFields, AFieldReadAsAnotherKindOrSizeIsRefused) {
  Particles<3> P;
  P.resize(2);
  EXPECT_THROW(P.data(P.id), std::logic_error);        // integers read as reals
  EXPECT_THROW(P.integers(P.mass), std::logic_error);  // reals read as integers
  EXPECT_THROW(P.as<Mat<3>>(P.x), std::logic_error);   // 3 components read as 9
  EXPECT_NO_THROW(P.as<Vec<3>>(P.x));
  EXPECT_NO_THROW(P.data(P.x));  // a vector field's components as doubles
}
