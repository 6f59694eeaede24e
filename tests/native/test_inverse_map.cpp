// inverse_map and base_charts on a base whose vertex has two fans: the charts
// must leave that vertex without one (it had a partial ring and no chart
// positions, which the inverse map read out of bounds: a crash through the
// Python binding, which checks only index ranges); and the back-map reading
// the inverse map's base vertices.
#include <gtest/gtest.h>

#include "ecmaps/backmap.h"
#include "ecmaps/base_charts.h"
#include "ecmaps/inverse_map.h"

using namespace ecmaps;

namespace {

// Two triangles that share only vertex 0 (a bowtie), mapped onto themselves.
struct Bowtie {
  std::vector<double> V = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  std::vector<int32_t> F = {0, 1, 2, 0, 3, 4};
  std::vector<int32_t> vertex_face = {0, 0, 0, 1, 1}, origin = {0, 1, 2, 3, 4};
  std::vector<double> bary = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1};
  MeshView mesh() const { return {V.data(), 5, F.data(), 2}; }
  ForwardMap map() const { return {mesh(), mesh(), vertex_face.data(), bary.data(), origin.data()}; }
};

}  // namespace

TEST(BaseCharts, AVertexWithTwoFansHasNoChart) {
  const Bowtie b;
  const BaseCharts charts(b.mesh());
  EXPECT_TRUE(charts.chart(0).ring.faces.empty());
  EXPECT_FALSE(charts.chart(0).flattened);
  // Its neighbours have a fan each (one face, open) and a chart.
  EXPECT_EQ(charts.chart(1).ring.faces, std::vector<int32_t>{0});
  EXPECT_TRUE(charts.chart(1).flattened);
}

TEST(InverseMap, ABaseVertexWithTwoFansIsReadWithoutItsChart) {
  const Bowtie b;
  const InverseMap inverse(b.map());
  for (int32_t f = 0; f < 2; ++f) {
    const SurfacePoint s = inverse.locate(f, Eigen::Vector3d(0.6, 0.2, 0.2));
    EXPECT_EQ(s.face, f);
    EXPECT_NEAR((s.bary - Eigen::Vector3d(0.6, 0.2, 0.2)).norm(), 0.0, 1e-12);
  }
  EXPECT_EQ(inverse.base_vertex_point(0).face, 0);
  EXPECT_EQ(inverse.base_vertex_point(0).on_vertex(), 0);
}

TEST(Backmap, ReadsTheBaseVerticesTheInverseMapLocated) {
  const Bowtie b;
  const InverseMap inverse(b.map());
  BackmapStats stats;
  const std::vector<SurfacePoint> points = backmap(inverse, stats);
  ASSERT_EQ(points.size(), 5u);
  for (int32_t j = 0; j < 5; ++j) {
    EXPECT_EQ(points[j].face, inverse.base_vertex_point(j).face);
    EXPECT_EQ(points[j].bary, inverse.base_vertex_point(j).bary);
    EXPECT_EQ(inverse.base_vertex_location(j), BaseVertexLocation::Original);
    // Every base vertex is an original vertex here: it maps onto itself.
    EXPECT_EQ(b.F[3 * points[j].face + points[j].on_vertex()], j);
  }
  EXPECT_EQ(stats.original_vertices, 5);
  EXPECT_EQ(stats.located + stats.nearest + stats.anywhere, 0);
}
