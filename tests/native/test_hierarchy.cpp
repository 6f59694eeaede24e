// hierarchy: levels, R_e independence, target, topology, with every invariant
// checked after every collapse (HierarchyOptions::debug_checks).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "ecmaps/parameterize.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

namespace {

Parameterization run(const OwnedMesh& m, int64_t target, double angle = -1) {
  ParameterizeOptions o;
  o.target_faces = target;
  o.debug_checks = true;
  o.features.angle_degrees = angle;
  return parameterize(m.view(), o);
}

}  // namespace

TEST(Hierarchy, TorusReachesTargetAndKeepsGenus) {
  Parameterization p = run(torus(), 60);
  EXPECT_TRUE(p.stats.target_reached);
  EXPECT_LE(p.stats.base_faces, 60);
  EXPECT_GE(p.stats.base_faces, 57);
  EXPECT_EQ(p.stats.base_topology.genus, 1);
  EXPECT_EQ(p.stats.base_topology.euler, 0);
  EXPECT_GE(p.stats.levels.size(), 2u);
}

TEST(Hierarchy, LevelsAreIndependentSetsOfCollapses) {
  // R_e locks the closed 1-ring of every V*, so one level removes at most
  // about a third of the vertices (two faces per collapse).
  Parameterization p = run(torus(48, 24), 100);
  const LevelStats& first = p.stats.levels.front();
  EXPECT_GT(first.collapses, 0);
  EXPECT_LT(first.collapses, 48 * 24 / 3);
  EXPECT_EQ(first.faces_before - first.faces_after, 2 * first.collapses);
}

TEST(Hierarchy, OctahedronStopsAtTheSmallestBase) {
  Parameterization p = run(octahedron(), 1);
  EXPECT_FALSE(p.stats.target_reached);
  EXPECT_EQ(p.stats.base_faces, 4);  // a tetrahedron
  EXPECT_EQ(p.stats.warnings.size(), 1u);
}

TEST(Hierarchy, TetrahedronIsAlreadyMinimal) {
  Parameterization p = run(tetrahedron(), 1);
  EXPECT_EQ(p.stats.base_faces, 4);
  EXPECT_EQ(p.stats.levels.size(), 1u);
  EXPECT_EQ(p.stats.levels[0].collapses, 0);
}

TEST(Hierarchy, CylinderKeepsBothBoundaryLoops) {
  Parameterization p = run(cylinder(), 20);
  EXPECT_EQ(p.stats.base_topology.boundary_loops, 2);
  EXPECT_EQ(p.stats.base_topology.components, 1);
  EXPECT_EQ(p.stats.base_topology.euler, 0);
  // Boundary vertices keep to the boundary: every one maps onto a base boundary edge.
  for (int v = 0; v < 12; ++v) {
    int zeros = 0;
    for (int k = 0; k < 3; ++k) zeros += p.vertex_bary[3 * v + k] == 0.0;
    EXPECT_GE(zeros, 1) << "boundary vertex " << v;
  }
}

TEST(Hierarchy, FlatFanBecomesASmallDisk) {
  Parameterization p = run(flat_fan(8, 3), 1);
  EXPECT_EQ(p.stats.base_topology.boundary_loops, 1);
  EXPECT_EQ(p.stats.base_topology.euler, 1);
  EXPECT_LE(p.stats.base_faces, 8);
}

TEST(Hierarchy, OctahedronFeaturesKeepAllCorners) {
  // Every vertex is a feature corner at 60 degrees: nothing may move.
  Parameterization p = run(octahedron(), 4, 60.0);
  EXPECT_EQ(p.stats.base_faces, 8);
}

namespace {

// A level above kPartsMinFaces runs in parts on several threads (docs/DESIGN.md
// decision 14); the base and the map must not depend on the thread count.
Parameterization run_threads(const OwnedMesh& m, int threads, double angle) {
  ParameterizeOptions o;
  o.target_faces = 400;
  o.threads = threads;
  o.features.angle_degrees = angle;
  return parameterize(m.view(), o);
}

void expect_same(const Parameterization& x, const Parameterization& y) {
  EXPECT_EQ(x.base_vertices, y.base_vertices);
  EXPECT_EQ(x.base_faces, y.base_faces);
  EXPECT_EQ(x.base_vertex_origin, y.base_vertex_origin);
  EXPECT_EQ(x.base_constraint_edges, y.base_constraint_edges);
  EXPECT_EQ(x.vertex_face, y.vertex_face);
  EXPECT_EQ(x.vertex_bary, y.vertex_bary);
  EXPECT_EQ(x.stats.orientation_checks, y.stats.orientation_checks);
}

}  // namespace

TEST(Hierarchy, TheSameBaseAndMapForAnyNumberOfThreads) {
  // A torus (closed), and a cylinder with features at its rims (boundary chains).
  for (const auto& [mesh, angle] : {std::pair{torus(160, 80), -1.0}, std::pair{cylinder(160, 60), 30.0}}) {
    const Parameterization one = run_threads(mesh, 1, angle);
    ASSERT_GT(one.stats.levels.front().part_collapses, one.stats.levels.front().collapses / 2)
        << "the first level should run mostly in parts";
    for (int threads : {2, 3, 8}) expect_same(one, run_threads(mesh, threads, angle));
  }
}

TEST(Hierarchy, TheExactCheckInPartsGivesTheSameResultForAnyNumberOfThreads) {
  // With the exact fold check at every change, a part's check reads the fans
  // of base vertices: one out of its part's reach defers the collapse, so the
  // outcome still does not depend on the threads.
  for (const auto& [mesh, angle] : {std::pair{torus(160, 80), -1.0}, std::pair{cylinder(160, 60), 30.0}}) {
    auto with = [&, &mesh = mesh, angle = angle](int threads) {
      ParameterizeOptions o;
      o.target_faces = 400;
      o.threads = threads;
      o.features.angle_degrees = angle;
      o.exact_every_change = true;
      return parameterize(mesh.view(), o);
    };
    const Parameterization one = with(1);
    EXPECT_EQ(one.stats.inverted_images, 0);
    EXPECT_EQ(one.stats.watched_faces, mesh.view().num_faces);
    ASSERT_GT(one.stats.levels.front().part_collapses, one.stats.levels.front().collapses / 2);
    for (int threads : {2, 3}) expect_same(one, with(threads));
  }
}

TEST(Hierarchy, PartsKeepEveryInvariant) {
  // debug_checks checks every invariant after every collapse, in parts too.
  ParameterizeOptions o;
  o.target_faces = 2000;
  o.debug_checks = true;
  Parameterization p = parameterize(torus(96, 48).view(), o);
  EXPECT_GT(p.stats.levels.front().part_collapses, 0);
  EXPECT_TRUE(p.stats.target_reached);
  EXPECT_EQ(p.stats.base_topology.genus, 1);
}

// A NaN weight made every priority NaN, which no sort may be given; a normal
// turn of 0 built no base at all. Each is refused by name before any work.
TEST(Hierarchy, MeaninglessOptionsAreRefusedByName) {
  const OwnedMesh m = torus();
  auto refused = [&](auto set, const std::string& name) {
    ParameterizeOptions o;
    o.target_faces = 60;
    set(o);
    try {
      parameterize(m.view(), o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).rfind(name + " must be", 0) == 0;
    }
    return false;
  };
  EXPECT_TRUE(refused([](ParameterizeOptions& o) { o.shape_weight = NAN; }, "shape_weight"));
  EXPECT_TRUE(refused([](ParameterizeOptions& o) { o.shape_weight = -1; }, "shape_weight"));
  EXPECT_TRUE(refused([](ParameterizeOptions& o) { o.constraint_weight = INFINITY; }, "constraint_weight"));
  EXPECT_TRUE(refused([](ParameterizeOptions& o) { o.max_normal_turn_degrees = 0; }, "max_normal_turn"));
  EXPECT_TRUE(refused([](ParameterizeOptions& o) { o.ratio = NAN; }, "ratio"));
  EXPECT_FALSE(refused([](ParameterizeOptions& o) { o.shape_weight = 0; }, "shape_weight"));
}
