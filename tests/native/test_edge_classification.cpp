// edge_classification: the four cases of §2.4 on a base built by hand, and
// the cross points of §3 step 1.
#include <gtest/gtest.h>

#include "ecmaps/backmap.h"
#include "ecmaps/edge_classification.h"
#include "ecmaps/flatten.h"

using namespace ecmaps;

namespace {

// A flat 3x3 grid of base vertices (id = 3 y + x), each square split along
// its (x, y)-(x+1, y+1) diagonal: 8 faces, counter-clockwise seen from +z.
struct HandBase {
  std::vector<double> BV;
  std::vector<int32_t> BF;
  HandBase() {
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) BV.insert(BV.end(), {double(x), double(y), 0.0});
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) {
        int a = 3 * y + x, b = a + 1, c = a + 4, d = a + 3;
        BF.insert(BF.end(), {a, b, c});  // lower-right triangle
        BF.insert(BF.end(), {a, c, d});  // upper-left triangle
      }
  }
  // The face holding (x, y) and its barycentrics (exact in the plane).
  void locate(double x, double y, int32_t& face, std::array<double, 3>& w) const {
    for (int f = 0; f < 8; ++f) {
      Vec2 p[3];
      for (int k = 0; k < 3; ++k) p[k] = Vec2(BV[3 * BF[3 * f + k]], BV[3 * BF[3 * f + k] + 1]);
      Eigen::Vector3d b;
      if (barycentric(Vec2(x, y), p[0], p[1], p[2], b) && b.minCoeff() >= 0) {
        face = f, w = {b[0], b[1], b[2]};
        return;
      }
    }
    face = -1;
  }
};

struct HandMap {
  HandBase base;
  std::vector<double> V;
  std::vector<int32_t> F, vertex_face, origin = std::vector<int32_t>(9, -1);
  std::vector<double> bary;
  void add(double x, double y) {
    V.insert(V.end(), {x, y, 0.0});
    int32_t f;
    std::array<double, 3> w;
    base.locate(x, y, f, w);
    vertex_face.push_back(f);
    bary.insert(bary.end(), w.begin(), w.end());
  }
  ForwardMap view() const {
    return {{V.data(), int64_t(V.size() / 3), F.data(), int64_t(F.size() / 3)},
            {base.BV.data(), 9, base.BF.data(), 8},
            vertex_face.data(),
            bary.data(),
            origin.data()};
  }
};

std::vector<int32_t> sequence_of(const EdgeClassification& ec, int32_t i, int32_t j) {
  for (size_t e = 0; e < ec.edges.size(); ++e)
    if (ec.edges[e] == std::array<int32_t, 2>{std::min(i, j), std::max(i, j)})
      return std::vector<int32_t>(ec.sequence_faces.begin() + ec.sequence_start[e],
                                  ec.sequence_faces.begin() + ec.sequence_start[e + 1]);
  return {};
}

}  // namespace

// Faces: 0 (0,1,4), 1 (0,4,3), 2 (1,2,5), 3 (1,5,4), 4 (3,4,7), 5 (3,7,6),
// 6 (4,5,8), 7 (4,8,7); vertex 4 is the centre (1, 1).
TEST(EdgeClassification, TheFourCasesOfThePaper) {
  HandMap m;
  m.add(0.7, 0.2);  // 0 in face 0
  m.add(0.8, 0.5);  // 1 in face 0
  m.add(0.2, 0.7);  // 2 in face 1
  m.add(1.3, 0.7);  // 3 in face 3
  m.add(1.8, 1.7);  // 4 in face 6
  m.add(1.9, 0.2);  // 5 in face 2
  ASSERT_EQ(m.vertex_face, (std::vector<int32_t>{0, 0, 1, 3, 6, 2}));
  m.F = {0, 1, 2, 0, 3, 1, 2, 3, 4, 0, 4, 3, 2, 5, 3};
  EdgeClassification ec = classify_edges(m.view());
  // 1. both ends in one face
  EXPECT_EQ(sequence_of(ec, 0, 1), (std::vector<int32_t>{0}));
  // 2. faces sharing an edge: 0 and 1 share (0,4); 0 and 3 share (1,4)
  EXPECT_EQ(sequence_of(ec, 0, 2), (std::vector<int32_t>{0, 1}));
  EXPECT_EQ(sequence_of(ec, 0, 3), (std::vector<int32_t>{0, 3}));
  // 3. only vertex 4 shared: the way round with the smaller angle sum at 4.
  //    1 -> 3: through face 0 (45 deg) rather than 4, 7, 6 (180 deg)
  EXPECT_EQ(sequence_of(ec, 2, 3), (std::vector<int32_t>{1, 0, 3}));
  //    0 -> 6: through face 3 (90 deg) rather than 1, 4, 7 (180 deg)
  EXPECT_EQ(sequence_of(ec, 0, 4), (std::vector<int32_t>{0, 3, 6}));
  // 4. no common vertex: face 1 to face 2 through 0 and 3 (adjacent across (1,4))
  EXPECT_EQ(sequence_of(ec, 2, 5), (std::vector<int32_t>{1, 0, 3, 2}));
  EXPECT_EQ(ec.case_count[int(CrossCase::SameFace)], 1);
  EXPECT_GE(ec.case_count[int(CrossCase::SharedEdge)], 2);
  EXPECT_GE(ec.case_count[int(CrossCase::SharedVertex)], 2);
  EXPECT_EQ(ec.case_count[int(CrossCase::FourFaces)], 1);
  EXPECT_EQ(ec.case_count[int(CrossCase::Failed)], 0);
  // Equal division for n > 2: the three-face sequence gets cross points at 1/3 and 2/3.
  int thirds = 0;
  for (const CrossPoint& c : ec.cross_points)
    if (ec.edges[c.edge] == std::array<int32_t, 2>{2, 3})
      thirds += std::abs(c.t - 1.0 / 3) < 1e-12 || std::abs(c.t - 2.0 / 3) < 1e-12;
  EXPECT_EQ(thirds, 2);
  EXPECT_GT(ec.divided_points, 0);
}

TEST(EdgeClassification, HingeCrossPointIsExactOnAFlatBase) {
  HandMap m;
  m.add(0.7, 0.2);  // face 0
  m.add(0.2, 0.7);  // face 1: the segment crosses the diagonal (0,0)-(1,1) at (0.45, 0.45)
  m.F = {0, 1, 0};
  EdgeClassification ec = classify_edges(m.view());
  ASSERT_EQ(ec.cross_points.size(), 1u);
  const CrossPoint& c = ec.cross_points[0];
  EXPECT_NEAR(c.t, 0.5, 1e-12);
  EXPECT_EQ(c.base_u, 0);
  EXPECT_EQ(c.base_v, 4);
  EXPECT_NEAR(c.s, 0.45, 1e-12);
}
