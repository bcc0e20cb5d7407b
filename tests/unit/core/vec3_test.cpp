#include <gtest/gtest.h>

#include "core/expected.hpp"
#include "core/rng.hpp"
#include "core/vec3.hpp"

using namespace grainlab;

TEST(Vec3, CrossIsOrthogonalAndRightHanded) {
  const Vec3 ex{1, 0, 0}, ey{0, 1, 0};
  EXPECT_EQ(cross(ex, ey), (Vec3{0, 0, 1}));
  const Vec3 a{0.3, -1.2, 2.5}, b{-0.7, 0.4, 1.1};
  EXPECT_NEAR(dot(cross(a, b), a), 0.0, 1e-14);
  EXPECT_NEAR(dot(cross(a, b), b), 0.0, 1e-14);
}

TEST(Mat3, OuterProductAndTranspose) {
  const Mat3 m = outer(Vec3{1, 2, 3}, Vec3{4, 5, 6});
  EXPECT_DOUBLE_EQ(m(1, 2), 12.0);
  EXPECT_DOUBLE_EQ(transpose(m)(2, 1), 12.0);
  EXPECT_DOUBLE_EQ(m.trace(), 4 + 10 + 18);
}

TEST(Rng, SameSeedSameStreamAndUniformInRange) {
  Rng a(42), b(42);
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const double u = a.uniform();
    ASSERT_EQ(u, b.uniform());
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.01);  // 4.5 sigma of the mean of 1e4 uniforms
}

TEST(Expected, CarriesValueOrError) {
  Expected<int> ok = 3;
  Expected<int> bad = make_error("bad {}", 7);
  ASSERT_TRUE(ok);
  EXPECT_EQ(*ok, 3);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "bad 7");
}
