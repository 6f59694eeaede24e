// vertex_removal: the hole triangulations of the MAPS baseline.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "ecmaps/vertex_removal.h"

using namespace ecmaps;

TEST(VertexRemoval, ConvexPolygonsHaveCatalanManyTriangulations) {
  const int64_t expected[] = {1, 2, 5, 14, 42, 132, 429, 1430};  // n = 3 .. 10
  for (int n = 3; n <= 10; ++n) {
    const std::vector<Triangulation> all = triangulations(n);
    EXPECT_EQ(int64_t(all.size()), catalan(n - 2)) << n;
    EXPECT_EQ(int64_t(all.size()), expected[n - 3]) << n;
    // Each is a triangulation: n - 2 triangles, every diagonal set distinct.
    std::set<std::set<std::pair<int, int>>> seen;
    for (const Triangulation& t : all) {
      ASSERT_EQ(int(t.size()), n - 2);
      std::set<std::pair<int, int>> diagonals;
      for (const auto& tri : t) {
        EXPECT_TRUE(tri[0] < tri[1] && tri[1] < tri[2]);  // counter-clockwise on the polygon
        for (int k = 0; k < 3; ++k) {
          const int a = tri[k], b = tri[(k + 1) % 3];
          const int lo = std::min(a, b), hi = std::max(a, b);
          if (hi - lo != 1 && !(lo == 0 && hi == n - 1)) diagonals.insert({lo, hi});
        }
      }
      EXPECT_EQ(int(diagonals.size()), n - 3);
      seen.insert(diagonals);
    }
    EXPECT_EQ(seen.size(), all.size());
  }
  EXPECT_EQ(catalan(10), 16796);  // the valence-12 cap of MAPS
}

namespace {

// The smallest angle of a triangle of points in the plane, negated: lower is better.
double sharpness(const std::vector<Vec2>& p, int a, int b, int c) {
  double smallest = M_PI;
  const int v[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    const Vec2 u = p[v[(k + 1) % 3]] - p[v[k]], w = p[v[(k + 2) % 3]] - p[v[k]];
    smallest = std::min(smallest, std::atan2(std::abs(u.x() * w.y() - u.y() * w.x()), u.dot(w)));
  }
  return -smallest;
}

}  // namespace

TEST(VertexRemoval, PicksTheBestTriangulationOfKnownHoles) {
  // A rhombus long along x: the short diagonal (1, 3) keeps the angles wide.
  const std::vector<Vec2> rhombus = {{-3, 0}, {0, -1}, {3, 0}, {0, 1}};
  TriangulationChoice c = best_triangulation(4, [&](int a, int b, int d) { return sharpness(rhombus, a, b, d); });
  EXPECT_EQ(c.rated, 2);
  ASSERT_EQ(c.triangles.size(), 2u);
  for (const auto& t : c.triangles) EXPECT_TRUE((t[0] == 1 || t[1] == 1) && (t[1] == 3 || t[2] == 3));
  // A regular hexagon scored by the triangles' squared perimeters: the sum is
  // the boundary plus twice the squared diagonals, so the best of all 14 uses
  // three short diagonals only (9 against 10 for a fan): the central triangle
  // (0,2,4), or its twin (1,3,5).
  std::vector<Vec2> hex;
  for (int i = 0; i < 6; ++i) hex.push_back({std::cos(i * M_PI / 3), std::sin(i * M_PI / 3)});
  auto perimeter2 = [&](int a, int b, int d) {
    return (hex[a] - hex[b]).squaredNorm() + (hex[b] - hex[d]).squaredNorm() + (hex[d] - hex[a]).squaredNorm();
  };
  c = best_triangulation(6, perimeter2);
  EXPECT_EQ(c.rated, 14);
  std::set<std::array<int, 3>> got(c.triangles.begin(), c.triangles.end());
  EXPECT_TRUE(got.count({0, 2, 4}) == 1 || got.count({1, 3, 5}) == 1) << "the central triangle";
  EXPECT_NEAR(c.score, 6 * 1.0 + 2 * 9.0, 1e-12);
  // A forbidden triangle (+inf) is never chosen.
  c = best_triangulation(5, [](int a, int, int d) { return (a == 0 && d == 4) ? INFINITY : 1.0; });
  EXPECT_TRUE(std::isinf(c.score));  // every triangulation of a pentagon holds edge (0, 4) in one triangle
}

TEST(VertexRemoval, AboveTheCapEarsAreCutGreedily) {
  std::vector<Vec2> ring;
  for (int i = 0; i < 16; ++i) ring.push_back({std::cos(i * M_PI / 8), std::sin(i * M_PI / 8)});
  const TriangulationChoice c =
      best_triangulation(16, [&](int a, int b, int d) { return sharpness(ring, a, b, d); }, 12);
  EXPECT_TRUE(c.greedy);
  EXPECT_EQ(int(c.triangles.size()), 14);
  EXPECT_EQ(c.rated, 13);  // one rating round per cut
  double area = 0;
  for (const auto& t : c.triangles) {
    const Vec2 u = ring[t[1]] - ring[t[0]], w = ring[t[2]] - ring[t[0]];
    const double a = 0.5 * (u.x() * w.y() - u.y() * w.x());
    EXPECT_GT(a, 0);  // counter-clockwise, none turned over
    area += a;
  }
  EXPECT_NEAR(area, 0.5 * 16 * std::sin(M_PI / 8), 1e-12);  // the polygon, covered once
}
