// validate: each defect class is named with its count and first indices.
#include <gtest/gtest.h>

#include "ecmaps/validate.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

namespace {

std::string error_of(const OwnedMesh& m) {
  try {
    validate(m.view());
  } catch (const InvalidMeshError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Validate, AcceptsTheTinyMeshes) {
  for (const OwnedMesh& m : {tetrahedron(), octahedron(), flat_fan(), cylinder(), torus()}) EXPECT_EQ(error_of(m), "");
  EXPECT_EQ(validate(cylinder().view()).boundary_edges, 24);
}

TEST(Validate, Empty) {
  EXPECT_NE(error_of(OwnedMesh{}).find("empty mesh"), std::string::npos);
}

TEST(Validate, OutOfRange) {
  OwnedMesh m = octahedron();
  m.F[7] = 99;
  EXPECT_NE(error_of(m).find("out-of-range index: 1 face refers to missing vertices"), std::string::npos)
      << error_of(m);
}

TEST(Validate, NonFinite) {
  OwnedMesh m = octahedron();
  m.V[7] = NAN;
  EXPECT_NE(error_of(m).find("NaN/Inf coordinate: 1 vertex has non-finite coordinates"), std::string::npos);
  EXPECT_NE(error_of(m).find("(first: 2)"), std::string::npos);
}

TEST(Validate, Degenerate) {
  OwnedMesh m = octahedron();
  m.F[4] = m.F[3];
  EXPECT_NE(error_of(m).find("degenerate face"), std::string::npos);
}

TEST(Validate, Duplicate) {
  OwnedMesh m = octahedron();
  m.F.insert(m.F.end(), {4, 2, 0});
  EXPECT_NE(error_of(m).find("duplicate face: 1 face repeats another face's vertices"), std::string::npos);
}

TEST(Validate, NonManifoldEdge) {
  OwnedMesh m = octahedron();
  m.V.insert(m.V.end(), {0.3, 0.3, 3});
  m.F.insert(m.F.end(), {0, 2, 6});
  EXPECT_NE(error_of(m).find("non-manifold edge: 1 edge is shared by more than two faces"), std::string::npos)
      << error_of(m);
}

TEST(Validate, Orientation) {
  OwnedMesh m = octahedron();
  std::swap(m.F[0], m.F[1]);
  EXPECT_NE(error_of(m).find("inconsistent orientation"), std::string::npos);
}

TEST(Validate, NonManifoldVertexOfTwoTetrahedraSharingAVertex) {
  OwnedMesh a = tetrahedron(), b = tetrahedron();
  OwnedMesh m = a;
  for (size_t i = 0; i < b.V.size(); ++i) m.V.push_back(b.V[i] + (i % 3 == 0 ? 4.0 : 0.0));
  for (int32_t v : b.F) m.F.push_back(v == 0 ? 0 : v + 4);  // vertex 0 is shared
  EXPECT_NE(error_of(m).find("non-manifold vertex: 1 vertex joins separate fans of faces (first: 0)"),
            std::string::npos)
      << error_of(m);
}
