// metrics: topology of the tiny meshes and triangle quality.
#include <gtest/gtest.h>

#include "ecmaps/metrics.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(Metrics, TopologyOfTheTinyMeshes) {
  Topology t = topology(torus().view());
  EXPECT_EQ(t.genus, 1);
  EXPECT_EQ(t.euler, 0);
  t = topology(cylinder().view());
  EXPECT_EQ(t.boundary_loops, 2);
  EXPECT_EQ(t.genus, 0);
  t = topology(octahedron().view());
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.components, 1);
  t = topology(flat_fan().view());
  EXPECT_EQ(t.boundary_loops, 1);
  EXPECT_EQ(t.euler, 1);
}

TEST(Metrics, EquilateralTrianglesHaveQualityOne) {
  OwnedMesh m{{0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0}, {0, 1, 2}};
  TriangleQuality q = triangle_quality(m.view());
  EXPECT_NEAR(q.min_angle_mean, 60.0, 1e-9);
  EXPECT_NEAR(q.radius_ratio_mean, 1.0, 1e-12);
  OwnedMesh right{{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2}};
  EXPECT_NEAR(triangle_quality(right.view()).min_angle_mean, 45.0, 1e-9);
}
