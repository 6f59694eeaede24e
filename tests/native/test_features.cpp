// features: dihedral angle detection, explicit edges, boundary edges and kinds.
#include <gtest/gtest.h>

#include "ecmaps/features.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(Features, OctahedronEdgesAreSharpAtAnyAngleBelow109) {
  OwnedMesh m = octahedron();
  FeatureOptions o;
  o.angle_degrees = 60;  // the octahedron's normals differ by 70.5 degrees
  FeatureGraph g = build_features(m.view(), o);
  EXPECT_EQ(g.feature_edges, 12);
  for (int v = 0; v < 6; ++v) EXPECT_EQ(g.kind[v], VertexKind::Corner);  // feature valence 4
  o.angle_degrees = 80;
  EXPECT_EQ(build_features(m.view(), o).feature_edges, 0);
}

TEST(Features, CylinderBoundaryLoopsAreChains) {
  OwnedMesh m = cylinder(12, 4);
  FeatureGraph g = build_features(m.view(), FeatureOptions{});
  EXPECT_EQ(g.boundary_edges, 24);
  EXPECT_EQ(g.feature_edges, 0);
  EXPECT_EQ(g.corners, 0);
  for (int v = 0; v < 12; ++v) EXPECT_EQ(g.kind[v], VertexKind::Chain);
  EXPECT_EQ(g.kind[12], VertexKind::Interior);
}

TEST(Features, ExplicitChainHasCornersAtItsEnds) {
  OwnedMesh m = torus();
  FeatureOptions o;
  o.edges = {{0, 12}, {12, 24}, {36, 24}};  // a path of three edges along the outer equator
  FeatureGraph g = build_features(m.view(), o);
  EXPECT_EQ(g.feature_edges, 3);
  EXPECT_EQ(g.kind[0], VertexKind::Corner);
  EXPECT_EQ(g.kind[12], VertexKind::Chain);
  EXPECT_EQ(g.kind[36], VertexKind::Corner);
  EXPECT_EQ(g.corners, 2);
}

TEST(Features, AListedNonEdgeIsAnError) {
  OwnedMesh m = torus();
  FeatureOptions o;
  o.edges = {{0, 100}};
  EXPECT_THROW(build_features(m.view(), o), InvalidMeshError);
}
