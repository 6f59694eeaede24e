// hierarchy: levels, R_e independence, target, topology, with every invariant
// checked after every collapse (HierarchyOptions::debug_checks).
#include <gtest/gtest.h>

#include "ecmaps/parameterize.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

namespace {

Parameterization run(const OwnedMesh& m, int64_t target) {
  ParameterizeOptions o;
  o.target_faces = target;
  o.debug_checks = true;
  return parameterize(m.view(), o);
}

}  // namespace

TEST(Hierarchy, TorusReachesTargetAndKeepsGenus) {
  OwnedMesh m = torus();
  Parameterization p = run(m, 60);
  EXPECT_TRUE(p.stats.target_reached);
  EXPECT_LE(p.stats.base_faces, 60);
  EXPECT_GE(p.stats.base_faces, 57);
  EXPECT_EQ(p.stats.base_topology.genus, 1);
  EXPECT_EQ(p.stats.base_topology.euler, 0);
  EXPECT_GE(p.stats.levels.size(), 2u);
}

TEST(Hierarchy, OctahedronStopsAtTheSmallestBase) {
  OwnedMesh m = octahedron();
  Parameterization p = run(m, 1);
  EXPECT_FALSE(p.stats.target_reached);
  EXPECT_EQ(p.stats.base_faces, 4);  // a tetrahedron
  EXPECT_EQ(p.stats.warnings.size(), 1u);
}

TEST(Hierarchy, CylinderKeepsBothBoundaryLoops) {
  OwnedMesh m = cylinder();
  Parameterization p = run(m, 20);
  EXPECT_EQ(p.stats.base_topology.boundary_loops, 2);
  EXPECT_EQ(p.stats.base_topology.components, 1);
  EXPECT_EQ(p.stats.base_topology.euler, 0);
}
