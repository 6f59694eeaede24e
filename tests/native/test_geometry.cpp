// geometry: the closest point on a triangle (untangle's judge of folds and
// the inverse map's last resort), against a dense sampling of the triangle.
#include <gtest/gtest.h>

#include <random>

#include "ecmaps/geometry.h"

using namespace ecmaps;

TEST(Geometry, ClosestPointOnATriangleIsTheNearestOfAnySample) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 200;  // samples per side: the sampled minimum is within (side / n)^2 of the true one
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Vec3 P(2 * u(rng), 2 * u(rng), 2 * u(rng));
    Eigen::Vector3d w;
    const double d = closest_on_triangle(P, a, b, c, w);
    // The barycentrics name a point of the triangle at that distance.
    EXPECT_GE(w.minCoeff(), -1e-12);
    EXPECT_NEAR(w.sum(), 1.0, 1e-12);
    EXPECT_NEAR((w[0] * a + w[1] * b + w[2] * c - P).squaredNorm(), d, 1e-9);
    double sampled = INFINITY;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double s = double(i) / n, t = double(j) / n;
        sampled = std::min(sampled, ((1 - s - t) * a + s * b + t * c - P).squaredNorm());
      }
    const double side = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    EXPECT_LE(d, sampled + 1e-12);  // no sample is closer
    EXPECT_GE(d, std::pow(std::max(0.0, std::sqrt(sampled) - side / n), 2) - 1e-12);
  }
}

TEST(Geometry, ClosestPointOfAFlatTriangleIsOnItsEdges) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);  // no area: read by its edges
  Eigen::Vector3d w;
  EXPECT_NEAR(closest_on_triangle(Vec3(1.5, 1, 0), a, b, c, w), 1.0, 1e-15);
  EXPECT_NEAR(closest_on_triangle(Vec3(3, 0, 0), a, b, c, w), 1.0, 1e-15);
  EXPECT_NEAR(w[2], 1.0, 1e-15);
}
