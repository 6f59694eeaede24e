// quadric: plane errors and the best ratio along an edge.
#include <gtest/gtest.h>

#include "ecmaps/quadric.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(Quadric, PlaneErrorIsSquaredDistance) {
  Quadric q = Quadric::plane(Vec3(0, 0, 1), -2.0, 3.0);  // 3 (z - 2)^2
  EXPECT_DOUBLE_EQ(q.error(Vec3(5, -1, 2)), 0.0);
  EXPECT_DOUBLE_EQ(q.error(Vec3(0, 0, 4)), 12.0);
}

TEST(Quadric, BestRatioMinimisesAlongTheSegment) {
  Quadric q = Quadric::plane(Vec3(1, 0, 0), -0.25, 1.0);  // (x - 0.25)^2
  EXPECT_NEAR(q.best_ratio(Vec3(0, 0, 0), Vec3(1, 0, 0)), 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(q.best_ratio(Vec3(1, 0, 0), Vec3(2, 0, 0)), 0.0);  // clamped to the segment
}

TEST(Quadric, FlatMeshHasZeroErrorEverywhereOnIt) {
  OwnedMesh m = flat_fan();
  std::vector<std::vector<int32_t>> none(m.V.size() / 3);
  auto q = vertex_quadrics(m.view(), none, 10.0);
  EXPECT_NEAR(q[0].error(Vec3(0.3, -0.2, 0)), 0.0, 1e-12);
  EXPECT_GT(q[0].error(Vec3(0, 0, 0.5)), 0.1);
}

TEST(Quadric, ConstraintPlanesPinAFeatureEdge) {
  OwnedMesh m = flat_fan(8, 2);
  std::vector<std::vector<int32_t>> cn(m.V.size() / 3);
  cn[0] = {1};
  cn[1] = {0};
  auto free = vertex_quadrics(m.view(), std::vector<std::vector<int32_t>>(m.V.size() / 3), 10.0);
  auto pinned = vertex_quadrics(m.view(), cn, 10.0);
  Vec3 off(0, 0.3, 0);  // in the plane, but off the feature edge's line
  EXPECT_NEAR(free[0].error(off), 0.0, 1e-12);
  EXPECT_GT(pinned[0].error(off), 0.1);
}
