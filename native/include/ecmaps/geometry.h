// geometry: the triangle formulas the stages share, each written once
// (the collapse checks of §2.2, vertex removal, relaxation, the orientation
// check). Every function takes the corners in the triangle's own order.
#pragma once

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

}  // namespace ecmaps
