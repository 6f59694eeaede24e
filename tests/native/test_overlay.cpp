// overlay (docs/DESIGN.md decision 15): on a torus and an open cylinder taken
// down to small bases, every original triangle is a straight triangle in one
// base face or a fan of pieces in one chart; the pieces tile each triangle
// (their areas on it add up to its own); and the inverse map finds every
// parameter point in exactly one image and answers it from there, linearly.
#include <gtest/gtest.h>

#include <random>

#include "ecmaps/base_charts.h"
#include "ecmaps/edge_classification.h"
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
  for (int64_t t = 0; t < nf; ++t) {
    if (o.chart_of_triangle[size_t(t)] >= 0) {
      EXPECT_NEAR(area[size_t(t)], 0.5, 1e-9) << "triangle " << t;
    }
  }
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

// The edge classification and the overlay share their work over threads in
// fixed chunks (threads.h): the same cross points, pieces and base vertex
// points for 1, 2 and 3 threads, on a torus large enough to be cut in chunks.
TEST(Overlay, TheSameCrossPointsAndPiecesForAnyNumberOfThreads) {
  const OwnedMesh m = torus(96, 48);  // 9216 faces, 13824 edges: 16 chunks each
  const Parameterization p = run(m, 200);
  const ForwardMap map = forward(m, p);
  const BaseCharts charts(map.base);
  const EdgeClassification one = classify_edges(map, charts, {}, "test", 1);
  const Overlay laid = build_overlay(map, charts, one, {}, "test", 1);
  ASSERT_GT(laid.laid_out, 0);
  for (int threads : {2, 3}) {
    const EdgeClassification ec = classify_edges(map, charts, {}, "test", threads);
    EXPECT_EQ(ec.cases, one.cases);
    EXPECT_EQ(ec.sequence_start, one.sequence_start);
    EXPECT_EQ(ec.sequence_faces, one.sequence_faces);
    ASSERT_EQ(ec.cross_points.size(), one.cross_points.size());
    for (size_t c = 0; c < ec.cross_points.size(); ++c) {
      const CrossPoint &a = ec.cross_points[c], &b = one.cross_points[c];
      EXPECT_TRUE(a.edge == b.edge && a.t == b.t && a.t_exact == b.t_exact && a.base_u == b.base_u &&
                  a.base_v == b.base_v && a.s == b.s)
          << "cross point " << c << ", " << threads << " threads";
    }
    const Overlay o = build_overlay(map, charts, ec, {}, "test", threads);
    EXPECT_EQ(o.chart_of_triangle, laid.chart_of_triangle);
    EXPECT_EQ(o.laid_out, laid.laid_out);
    EXPECT_EQ(o.not_laid_out, laid.not_laid_out);
    ASSERT_EQ(o.pieces.size(), laid.pieces.size());
    for (size_t i = 0; i < o.pieces.size(); ++i)
      EXPECT_TRUE(o.pieces[i].triangle == laid.pieces[i].triangle && o.pieces[i].chart == laid.pieces[i].chart &&
                  o.pieces[i].z == laid.pieces[i].z && o.pieces[i].bary == laid.pieces[i].bary)
          << "piece " << i << ", " << threads << " threads";
    for (size_t j = 0; j < o.base_vertex_point.size(); ++j)
      EXPECT_TRUE(o.base_vertex_point[j].face == laid.base_vertex_point[j].face &&
                  o.base_vertex_point[j].bary == laid.base_vertex_point[j].bary)
          << "base vertex " << j;
  }
}
