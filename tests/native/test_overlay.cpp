// overlay (docs/DESIGN.md decision 15): on a torus and an open cylinder taken
// down to small bases, every original triangle is a straight triangle in one
// base face or a fan of pieces in one chart; the pieces tile each triangle
// (their areas on it add up to its own); and the inverse map finds every
// parameter point in exactly one image and answers it from there, linearly.
#include <gtest/gtest.h>

#include <random>

#include "ecmaps/inverse_map.h"
#include "ecmaps/overlay.h"
#include "ecmaps/parameterize.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

namespace {

Parameterization run(const OwnedMesh& m, int64_t target) {
  ParameterizeOptions o;
  o.target_faces = target;
  return parameterize(m.view(), o);
}

ForwardMap forward(const OwnedMesh& m, const Parameterization& p) {
  const MeshView base{p.base_vertices.data(), int64_t(p.base_vertices.size() / 3), p.base_faces.data(),
                      int64_t(p.base_faces.size() / 3)};
  return {m.view(), base, p.vertex_face.data(), p.vertex_bary.data(), p.base_vertex_origin.data()};
}

void expect_exact_overlay(const OwnedMesh& m, int64_t target) {
  const Parameterization p = run(m, target);
  const ForwardMap map = forward(m, p);
  const InverseMap inverse(map);
  const Overlay& o = inverse.overlay();
  const int64_t nf = m.view().num_faces;
  EXPECT_EQ(o.flat + o.laid_out + o.not_laid_out, nf);
  EXPECT_EQ(o.not_laid_out, 0);
  EXPECT_GT(o.laid_out, 0);
  // On the triangle (barycentrics b1, b2) each piece is positive and they add
  // up to the triangle's area, 1/2; in the chart each piece is positive.
  std::vector<double> area(size_t(nf), 0.0);
  for (const OverlayPiece& q : o.pieces) {
    const double on_triangle = ((q.bary[1][1] - q.bary[0][1]) * (q.bary[2][2] - q.bary[0][2]) -
                                (q.bary[1][2] - q.bary[0][2]) * (q.bary[2][1] - q.bary[0][1])) / 2;
    const Vec2 a = q.z[1] - q.z[0], b = q.z[2] - q.z[0];
    EXPECT_GT(on_triangle, 0.0);
    EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0.0);
    EXPECT_EQ(q.chart, o.chart_of_triangle[size_t(q.triangle)]);
    area[size_t(q.triangle)] += on_triangle;
  }
  for (int64_t t = 0; t < nf; ++t)
    if (o.chart_of_triangle[size_t(t)] >= 0) EXPECT_NEAR(area[size_t(t)], 0.5, 1e-9) << "triangle " << t;
  // Random parameter points: one image each, and the answer is a point of it.
  std::mt19937 rng(7);
  std::gamma_distribution<double> g(1.0, 1.0);
  const int32_t nb = int32_t(p.base_faces.size() / 3);
  for (int i = 0; i < 4000; ++i) {
    const int32_t f = int32_t(rng() % uint32_t(nb));
    Eigen::Vector3d w(g(rng), g(rng), g(rng));
    w /= w.sum();
    const std::vector<int32_t> held = inverse.holders(f, w);
    ASSERT_EQ(held.size(), 1u) << "base face " << f;
    const SurfacePoint s = inverse.locate(f, w);
    EXPECT_EQ(s.face, held[0]);
    EXPECT_GE(s.bary.minCoeff(), 0.0);
  }
  EXPECT_EQ(inverse.outside_pieces(), 0);
}

}  // namespace

TEST(Overlay, TorusIsCutIntoPiecesThatTileEveryTriangle) {
  expect_exact_overlay(torus(), 48);
}

TEST(Overlay, CylinderWithItsRimsIsCutIntoPiecesThatTileEveryTriangle) {
  expect_exact_overlay(cylinder(24, 12), 40);
}
