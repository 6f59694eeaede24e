// metrics: topology of the tiny meshes and triangle quality.
#include <gtest/gtest.h>

#include "ecmaps/metrics.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(Metrics, TopologyOfTheTinyMeshes) {
  Topology t = topology(torus().view());
  EXPECT_EQ(t.genus, 1);
  EXPECT_EQ(t.euler, 0);
  t = topology(cylinder().view());
  EXPECT_EQ(t.boundary_loops, 2);
  EXPECT_EQ(t.genus, 0);
  t = topology(octahedron().view());
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.components, 1);
  t = topology(flat_fan().view());
  EXPECT_EQ(t.boundary_loops, 1);
  EXPECT_EQ(t.euler, 1);
}

TEST(Metrics, EquilateralTrianglesHaveQualityOne) {
  OwnedMesh m{{0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0}, {0, 1, 2}};
  TriangleQuality q = triangle_quality(m.view());
  EXPECT_NEAR(q.min_angle_mean, 60.0, 1e-9);
  EXPECT_NEAR(q.radius_ratio_mean, 1.0, 1e-12);
  OwnedMesh right{{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2}};
  EXPECT_NEAR(triangle_quality(right.view()).min_angle_mean, 45.0, 1e-9);
}

// Distortion on hand-made maps whose singular values are known.
namespace {

struct TwoTriangles {
  std::vector<double> V = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  std::vector<int32_t> F = {0, 1, 2, 1, 3, 2};
  MeshView view() const { return {V.data(), 4, F.data(), 2}; }
  // Each face's image under the linear map M of the plane (then placed in 3D).
  std::vector<std::array<Vec3, 3>> mapped(const Eigen::Matrix2d& first, const Eigen::Matrix2d& second) const {
    std::vector<std::array<Vec3, 3>> out(2);
    for (int f = 0; f < 2; ++f)
      for (int k = 0; k < 3; ++k) {
        const int v = F[3 * f + k];
        const Eigen::Vector2d p = (f == 0 ? first : second) * Eigen::Vector2d(V[3 * v], V[3 * v + 1]);
        out[f][k] = Vec3(p.x(), p.y(), 0.0);
      }
    return out;
  }
};

}  // namespace

TEST(Metrics, DistortionOfASimilarityIsOne) {
  TwoTriangles m;
  Eigen::Matrix2d s;
  const double c = 3.0, a = 0.7;
  s << c * std::cos(a), -c * std::sin(a), c * std::sin(a), c * std::cos(a);  // rotate and scale by 3
  const Distortion d = distortion(m.view(), m.mapped(s, s));
  EXPECT_NEAR(d.conformal_mean, 1.0, 1e-12);
  EXPECT_NEAR(d.conformal_max, 1.0, 1e-12);
  EXPECT_NEAR(d.area_mean, 1.0, 1e-12);
  EXPECT_NEAR(d.l2_stretch, 1.0, 1e-12);
  EXPECT_EQ(d.degenerate, 0);
}

TEST(Metrics, DistortionOfAStretchAndAShear) {
  TwoTriangles m;
  Eigen::Matrix2d stretch, id = Eigen::Matrix2d::Identity(), shear;
  stretch << 2, 0, 0, 1;
  shear << 1, 1, 0, 1;
  // One face stretched by 2 along x, the other kept: areas 2A and A, so the
  // map's own area ratio is 1.5; s1 s2 / 1.5 = 4/3 and 2/3 (-> 3/2).
  Distortion d = distortion(m.view(), m.mapped(stretch, id));
  EXPECT_NEAR(d.conformal_max, 2.0, 1e-12);
  EXPECT_NEAR(d.conformal_mean, 1.5, 1e-12);
  EXPECT_NEAR(d.area_max, 1.5, 1e-12);
  EXPECT_NEAR(d.area_mean, 0.5 * (4.0 / 3.0) + 0.5 * 1.5, 1e-12);
  // Sander's L2 of the inverse: ((1/4 + 1) / 2 + 1) / 2, times the area ratio's root.
  EXPECT_NEAR(d.l2_stretch, std::sqrt(0.5 * (0.625 + 1.0) * 1.5), 1e-12);
  // A unit shear: singular values phi and 1/phi, so s1 / s2 = phi^2; area kept.
  d = distortion(m.view(), m.mapped(shear, shear));
  const double phi = 0.5 * (1 + std::sqrt(5.0));
  EXPECT_NEAR(d.conformal_max, phi * phi, 1e-12);
  EXPECT_NEAR(d.area_max, 1.0, 1e-12);
  EXPECT_NEAR(d.l2_stretch, std::sqrt(0.5 * (phi * phi + 1 / (phi * phi))), 1e-12);
}

TEST(Metrics, ADegenerateImageIsCountedNotAveraged) {
  TwoTriangles m;
  Eigen::Matrix2d flat, id = Eigen::Matrix2d::Identity();
  flat << 1, 0, 0, 0;
  const Distortion d = distortion(m.view(), m.mapped(flat, id));
  EXPECT_EQ(d.degenerate, 1);
  EXPECT_NEAR(d.conformal_max, 1.0, 1e-12);
}
