#include "dem/polygon.h"

#include <gtest/gtest.h>

using dem::Vec2;

TEST(Polygon, UnitSquareProperties)
{
  const std::vector<Vec2> sq{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto              p = dem::polygon_properties(sq);
  EXPECT_NEAR(p.area, 4.0, 1e-15);
  EXPECT_NEAR(p.centroid.x(), 1.0, 1e-15);
  EXPECT_NEAR(p.centroid.y(), 1.0, 1e-15);
  // Square of side s: J = s⁴/6.
  EXPECT_NEAR(p.polar_moment, 16.0 / 6.0, 1e-14);
  EXPECT_NEAR(p.equal_area_radius, std::sqrt(4.0 / M_PI), 1e-15);
  EXPECT_TRUE(dem::is_convex_ccw(sq.data(), 4));
}

TEST(Polygon, TriangleFarFromOrigin)
{
  const Vec2              o(1e3, -2e3);
  const std::vector<Vec2> tri{o + Vec2(0, 0), o + Vec2(3, 0), o + Vec2(0, 3)};
  const auto              p = dem::polygon_properties(tri);
  EXPECT_NEAR(p.area, 4.5, 1e-10);
  EXPECT_NEAR((p.centroid - (o + Vec2(1, 1))).norm(), 0.0, 1e-10);
  // Right isosceles triangle of legs b: J_centroid = b⁴/18.
  EXPECT_NEAR(p.polar_moment, 81.0 / 18.0, 1e-8);
  std::vector<Vec2> cw(tri.rbegin(), tri.rend());
  EXPECT_FALSE(dem::is_convex_ccw(cw.data(), 3));
}

// A pentagram turns left at every vertex and encloses a positive signed area, but winds
// round twice: not a convex polygon. The pentagon of the same points is.
TEST(Polygon, StarThatWindsTwiceIsNotConvex)
{
  std::vector<Vec2> star, pentagon;
  for (int k = 0; k < 5; ++k)
    {
      star.emplace_back(std::cos(0.3 + 4 * M_PI * k / 5), std::sin(0.3 + 4 * M_PI * k / 5));
      pentagon.emplace_back(std::cos(0.3 + 2 * M_PI * k / 5), std::sin(0.3 + 2 * M_PI * k / 5));
    }
  ASSERT_GT(dem::signed_area(star.data(), 5), 0);
  EXPECT_FALSE(dem::is_convex_ccw(star.data(), 5));
  EXPECT_TRUE(dem::is_convex_ccw(pentagon.data(), 5));
  // A horizontal edge does not count as a turn.
  const std::vector<Vec2> box{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(dem::is_convex_ccw(box.data(), 4));
}
