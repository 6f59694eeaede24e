// surface_map: single collapses on tiny meshes, with every point located and
// every image kept in orientation; refusals leave everything unchanged.
#include <gtest/gtest.h>

#include "ecmaps/hierarchy.h"
#include "ecmaps/parameterize.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(SurfaceMap, FullCollapseLocatesBothEnds) {
  OwnedMesh m = flat_fan(8, 3);
  FeatureGraph g = build_features(m.view(), FeatureOptions{});
  CollapseMesh mesh(m.view());
  SurfaceMap map(m.view(), g);
  Vec3 mid = 0.5 * (mesh.position(0) + mesh.position(1));
  ASSERT_EQ(map.try_collapse(mesh, {0, 1, 0.5, mid}, 0.0), Refusal::None);
  EXPECT_EQ(map.vertex_of(0), -1);  // a moved: original 0 is now a point
  EXPECT_EQ(map.vertex_of(1), -1);
  for (int i : {0, 1}) {
    int32_t f = map.point_face(i);
    ASSERT_GE(f, 0);
    EXPECT_TRUE(mesh.face_alive(f));
    EXPECT_GE(map.point_bary(i).minCoeff(), 0.0);
    EXPECT_NEAR(map.point_bary(i).sum(), 1.0, 1e-12);
  }
  check_invariants(mesh, map, 1);
  int64_t unplaced = 0;
  EXPECT_EQ(map.count_inverted_images(mesh, unplaced), 0);
  EXPECT_EQ(unplaced, 0);
}

TEST(SurfaceMap, HalfCollapseKeepsTheSurvivorAsAnOriginalVertex) {
  OwnedMesh m = flat_fan(8, 3);
  FeatureGraph g = build_features(m.view(), FeatureOptions{});
  CollapseMesh mesh(m.view());
  SurfaceMap map(m.view(), g);
  ASSERT_EQ(map.try_collapse(mesh, {0, 1, 0.0, mesh.position(0)}, 0.0), Refusal::None);
  EXPECT_EQ(map.vertex_of(0), 0);
  EXPECT_EQ(map.origin(0), 0);
  EXPECT_GE(map.point_face(1), 0);
}

TEST(SurfaceMap, BoundaryVertexCollapsedAlongTheBoundaryStaysOnIt) {
  OwnedMesh m = flat_fan(8, 3);
  FeatureGraph g = build_features(m.view(), FeatureOptions{});
  CollapseMesh mesh(m.view());
  SurfaceMap map(m.view(), g);
  const int32_t b = 17, a = 18;  // neighbours on the outer ring
  ASSERT_EQ(map.constraints().kind(b), VertexKind::Chain);
  ASSERT_TRUE(map.constraints().has_edge(a, b));
  ASSERT_EQ(map.try_collapse(mesh, {a, b, 0.0, mesh.position(a)}, 0.0), Refusal::None);
  const Face& t = mesh.face(map.point_face(b));
  const auto& w = map.point_bary(b);
  int zero = -1;
  for (int k = 0; k < 3; ++k)
    if (w[k] == 0.0) zero = k;
  ASSERT_GE(zero, 0) << "the removed boundary vertex is inside a face";
  EXPECT_TRUE(map.constraints().has_edge(t[(zero + 1) % 3], t[(zero + 2) % 3]));
}

TEST(SurfaceMap, RefusedCollapseChangesNothing) {
  OwnedMesh m = flat_fan(8, 2);
  FeatureGraph g = build_features(m.view(), FeatureOptions{});
  CollapseMesh mesh(m.view());
  SurfaceMap map(m.view(), g);
  // V* far outside the ring folds the collapsed triangles over in space.
  EXPECT_EQ(map.try_collapse(mesh, {0, 1, 0.5, Vec3(-5, 0, 0)}, 0.0), Refusal::Flip3D);
  // Two outer-ring vertices that are not neighbours: no such edge.
  EXPECT_EQ(map.try_collapse(mesh, {10, 12, 0.0, mesh.position(10)}, 0.0), Refusal::Topology);
  EXPECT_EQ(mesh.num_alive_faces(), m.faces());
  for (int i = 0; i < int(m.V.size() / 3); ++i) EXPECT_EQ(map.vertex_of(i), i);
}

TEST(SurfaceMap, EveryCollapseOfTheTorusKeepsAllInvariants) {
  // debug_checks runs check_invariants after every single collapse.
  ParameterizeOptions o;
  o.target_faces = 40;
  o.debug_checks = true;
  OwnedMesh m = torus();
  Parameterization p = parameterize(m.view(), o);
  EXPECT_EQ(p.stats.inverted_images, 0);
  EXPECT_EQ(p.stats.unplaced_images, 0);
  EXPECT_GT(p.stats.two_chart_collapses, 0);
}
