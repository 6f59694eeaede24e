// mesh: ordered rings, the link condition, and collapse + undo.
#include <gtest/gtest.h>

#include "ecmaps/hierarchy.h"
#include "ecmaps/mesh.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(Mesh, RingsAreOrderedFans) {
  OwnedMesh m = flat_fan(8, 2);
  CollapseMesh mesh(m.view());
  Ring r;
  ASSERT_TRUE(mesh.ring(0, r));
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.verts.size(), 8u);
  for (size_t i = 0; i < r.faces.size(); ++i) {  // face i is (0, verts[i], verts[i+1]) counter-clockwise
    const Face& f = mesh.face(r.faces[i]);
    int c = corner_of(f, 0);
    EXPECT_EQ(f[(c + 1) % 3], r.verts[i]);
    EXPECT_EQ(f[(c + 2) % 3], r.verts[(i + 1) % r.verts.size()]);
  }
  ASSERT_TRUE(mesh.ring(9, r));  // vertices 9..16 are the outer ring
  EXPECT_FALSE(r.closed);        // an open fan
  EXPECT_TRUE(mesh.is_boundary_vertex(9));
  EXPECT_FALSE(mesh.is_boundary_vertex(1));
}

TEST(Mesh, TetrahedronCannotCollapse) {
  OwnedMesh m = tetrahedron();
  CollapseMesh mesh(m.view());
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) EXPECT_FALSE(mesh.can_collapse(a, b));
}

TEST(Mesh, OctahedronCollapsesOnceThenIsATetrahedron) {
  OwnedMesh m = octahedron();
  CollapseMesh mesh(m.view());
  ASSERT_TRUE(mesh.can_collapse(0, 2));
  std::vector<int32_t> deleted;
  mesh.collapse(0, 2, mesh.position(0), deleted);
  EXPECT_EQ(deleted.size(), 2u);
  EXPECT_EQ(mesh.num_alive_faces(), 6);
  EXPECT_EQ(euler_characteristic(mesh), 2);
  // Five vertices of valence 3 and 4: only the collapses that keep valence >= 3 remain.
  int allowed = 0;
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b)
      if (mesh.vertex_alive(a) && mesh.vertex_alive(b)) {
        int32_t s[2];
        if (mesh.shared_faces(a, b, s) == 2) allowed += mesh.can_collapse(a, b);
      }
  EXPECT_GT(allowed, 0);
}

TEST(Mesh, InnerEdgeBetweenBoundaryVerticesIsRefused) {
  OwnedMesh m = cylinder(8, 1);  // one band: every edge joins boundary vertices
  CollapseMesh mesh(m.view());
  EXPECT_FALSE(mesh.can_collapse(0, 9));  // a diagonal across the band
}

TEST(Mesh, UndoRestoresEverything) {
  OwnedMesh m = torus();
  CollapseMesh mesh(m.view());
  CollapseMesh copy(m.view());
  std::vector<int32_t> deleted;
  CollapseMesh::Undo undo;
  mesh.collapse(0, 1, Vec3(9, 9, 9), deleted, &undo);
  mesh.undo(undo);
  EXPECT_EQ(mesh.num_alive_faces(), copy.num_alive_faces());
  for (int32_t f = 0; f < mesh.num_face_slots(); ++f) {
    EXPECT_EQ(mesh.face(f), copy.face(f));
    EXPECT_EQ(mesh.face_alive(f), copy.face_alive(f));
  }
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
    EXPECT_EQ(mesh.position(v), copy.position(v));
    auto a = mesh.vertex_faces(v), b = copy.vertex_faces(v);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
  }
}

TEST(Mesh, CollapsedTrianglesRefuseAFlip) {
  OwnedMesh m = flat_fan(8, 2);
  CollapseMesh mesh(m.view());
  double q;
  EXPECT_TRUE(mesh.collapsed_triangles_ok(0, 1, Vec3(0.5, 0, 0), 0.0, q));
  EXPECT_GT(q, 0.1);
  // Pulling the centre far outside the ring folds the fan over.
  EXPECT_FALSE(mesh.collapsed_triangles_ok(0, 1, Vec3(-5, 0, 0), 0.0, q));
}
