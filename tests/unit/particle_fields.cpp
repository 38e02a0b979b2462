// Particles::add: a name already held is the same field only with its components and kind; an
// effect that means another field by the same name is refused, not handed the other one.
#include <gtest/gtest.h>

#include "particles/particles.hpp"

#include <stdexcept>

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
