// flatten: the z^a map opens rings onto full and half disks, keeps order, and
// keeps a feature chain straight.
#include <gtest/gtest.h>

#include "ecmaps/flatten.h"

using namespace ecmaps;

namespace {

std::vector<Vec3> cone_ring(int n, double height) {
  std::vector<Vec3> r;
  for (int i = 0; i < n; ++i) r.push_back(Vec3(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), -height));
  return r;
}

double angle(const Vec2& z) {
  return std::atan2(z.y(), z.x());
}

}  // namespace

TEST(Flatten, ConeOpensOntoAFullDiskInOrder) {
  std::vector<Vec2> z;
  ASSERT_TRUE(za_flatten(Vec3::Zero(), cone_ring(6, 1.5), true, {-1, -1}, z));
  EXPECT_NEAR(z[0].y(), 0.0, 1e-15);  // ring vertex 0 on +X
  EXPECT_GT(z[0].x(), 0.0);
  for (int i = 0; i < 6; ++i)  // equal angles 60 degrees apart, counter-clockwise
    EXPECT_NEAR(orient2d(Vec2::Zero(), z[i], z[(i + 1) % 6]), orient2d(Vec2::Zero(), z[0], z[1]), 1e-12);
  EXPECT_NEAR(angle(z[1]), M_PI / 3, 1e-12);
}

TEST(Flatten, BoundaryRingOpensOntoAHalfDisk) {
  std::vector<Vec3> r = {Vec3(1, 0, 0), Vec3(0.5, 0.5, 0.1), Vec3(0, 1, 0), Vec3(-0.4, 0.4, -0.1), Vec3(-1, 0.1, 0)};
  std::vector<Vec2> z;
  ASSERT_TRUE(za_flatten(Vec3::Zero(), r, false, {-1, -1}, z));
  EXPECT_NEAR(angle(z[0]), 0.0, 1e-12);
  EXPECT_NEAR(angle(z[4]), M_PI, 1e-12);
  for (int i = 0; i + 1 < 5; ++i) EXPECT_GT(orient2d(Vec2::Zero(), z[i], z[i + 1]), 0);
}

TEST(Flatten, ChainSplitPutsTheChainOnAStraightLine) {
  // An uneven ring where ring vertices 1 and 4 are the chain neighbours.
  std::vector<Vec3> r = {Vec3(1, 0.2, 0),     Vec3(0.7, 0.9, 0.3), Vec3(-0.2, 1, 0),
                         Vec3(-1, 0.3, -0.2), Vec3(-0.6, -0.8, 0), Vec3(0.5, -0.9, 0.1)};
  std::vector<Vec2> z;
  ASSERT_TRUE(za_flatten(Vec3::Zero(), r, true, {1, 4}, z));
  EXPECT_NEAR(angle(z[1]), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(angle(z[4])), M_PI, 1e-12);
  // The point at the origin lies on the segment between the chain neighbours.
  EXPECT_NEAR(orient2d(z[1], Vec2::Zero(), z[4]), 0.0, 1e-12);
}

TEST(Flatten, ScaleInvariant) {
  std::vector<Vec2> z1, z2;
  std::vector<Vec3> r = cone_ring(7, 0.4), big;
  for (const Vec3& p : r) big.push_back(1e30 * p);
  ASSERT_TRUE(za_flatten(Vec3::Zero(), r, true, {-1, -1}, z1));
  ASSERT_TRUE(za_flatten(Vec3::Zero(), big, true, {-1, -1}, z2));
  for (int i = 0; i < 7; ++i) EXPECT_NEAR((z1[i] - z2[i]).norm(), 0.0, 1e-12);
}

TEST(Flatten, Barycentric) {
  Eigen::Vector3d w;
  ASSERT_TRUE(barycentric(Vec2(0.25, 0.25), Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), w));
  EXPECT_NEAR(w[0], 0.5, 1e-15);
  EXPECT_NEAR(w[1], 0.25, 1e-15);
  EXPECT_NEAR(w[2], 0.25, 1e-15);
  EXPECT_FALSE(barycentric(Vec2(0, 0), Vec2(0, 0), Vec2(1, 1), Vec2(2, 2), w));
}
