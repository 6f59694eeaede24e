// geometry: the triangle formulas the stages share, each written once
// (the collapse checks of §2.2, vertex removal, relaxation, the orientation
// check). Every function takes the corners in the triangle's own order.
#pragma once

#include <algorithm>
#include <cmath>

#include "ecmaps/common.h"

namespace ecmaps {

// Twice the area, along the normal (right-handed in the corner order).
inline Vec3 area_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }

// The sum of the squared edge lengths.
inline double squared_edges(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
}

// A triangle of the working mesh is a sliver (refused by every change of the
// mesh) when twice its area is at most this times its squared edges: scale-
// invariant, and far above rounding. The input's own rule (validate.h
// zero_area) is looser on purpose: an input is refused only when it is flat
// to rounding, while the hierarchy must not make near-flat triangles.
constexpr double kSliverArea = 1e-12;
inline bool is_sliver(double twice_area, double edges2) { return !(twice_area > kSliverArea * edges2); }

// Shape quality 4 sqrt(3) area / sum of squared edges: 1 for an equilateral
// triangle, 0 for a flat one.
inline double shape_quality(double twice_area, double edges2) {
  return edges2 > 0 ? 2.0 * std::sqrt(3.0) * twice_area / edges2 : 0.0;
}

// The point of triangle (a, b, c) closest to P, as barycentrics `w`, and its
// squared distance: inside the triangle's plane projection the foot of the
// perpendicular, else the closest point of the nearest edge. A flat triangle
// is read by its edges.
inline double closest_on_triangle(const Vec3& P, const Vec3& a, const Vec3& b, const Vec3& c,
                                  Eigen::Vector3d& w) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = P - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double denom = d00 * d11 - d01 * d01;
  if (denom > 0) {
    const double b1 = (d11 * d20 - d01 * d21) / denom, b2 = (d00 * d21 - d01 * d20) / denom;
    if (b1 >= 0 && b2 >= 0 && b1 + b2 <= 1) {
      w = Eigen::Vector3d(1 - b1 - b2, b1, b2);
      return (v2 - b1 * v0 - b2 * v1).squaredNorm();
    }
  }
  const Vec3* q[3] = {&a, &b, &c};
  double best = INFINITY;
  w = Eigen::Vector3d(1, 0, 0);  // (only NaN corners leave it so)
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = *q[(k + 1) % 3] - *q[k];
    const double len2 = e.squaredNorm();
    const double s = len2 > 0 ? std::clamp((P - *q[k]).dot(e) / len2, 0.0, 1.0) : 0.0;
    const double d = (P - (*q[k] + s * e)).squaredNorm();
    if (d < best) {
      best = d;
      w = Eigen::Vector3d::Zero();
      w[k] = 1.0 - s, w[(k + 1) % 3] = s;
    }
  }
  return best;
}

}  // namespace ecmaps
