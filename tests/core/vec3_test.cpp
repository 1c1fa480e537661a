#include <gtest/gtest.h>

#include "core/vec3.hpp"

namespace trajopt {
TEST(Vec3, CrossProductIsRightHanded) {
  const Vec3<double> ex{1, 0, 0}, ey{0, 1, 0};
  const auto ez = cross(ex, ey);
  EXPECT_EQ(ez.x, 0.0);
  EXPECT_EQ(ez.y, 0.0);
  EXPECT_EQ(ez.z, 1.0);
}
TEST(Vec3, NormOfPythagoreanTriple) { EXPECT_DOUBLE_EQ(norm(Vec3<double>{3, 4, 12}), 13.0); }
}  // namespace trajopt
