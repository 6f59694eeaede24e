// flatten: the z^a conformal map of a vertex 1-ring (paper §2.3, after MAPS and
// Duchamp et al. 1997). The centre goes to the origin and ring vertex i to
//     z_i = (r_i / r_max)^a * exp(i * a * phi_i),
// where phi_i is the angle at the centre accumulated from ring vertex 0 and the
// scale a opens the ring onto a full disk (interior, a = 2pi / Theta) or a
// half-disk (boundary, a = pi / Theta). For a vertex on a feature chain, each of
// the two sectors between the chain's edges is opened onto a half-disk, so the
// chain stays a straight line through the origin: points on it stay on it.
// A face (centre, ring i, ring i+1) maps linearly onto (0, z_i, z_i+1).
#pragma once

#include <cmath>

#include "ecmaps/common.h"

namespace ecmaps {

// ring: positions of the ring vertices in order; closed: interior vertex.
// chain_split: for a closed ring on a feature chain, the indices of the two
// chain neighbours (else {-1, -1}). Returns false on a degenerate ring.
// open_as_is: an open ring keeps its true angles (scaled down only past 1.9 pi)
// instead of opening onto a half-disk: a chart without the half-disk's
// degenerate single-face case, for looking points up rather than mapping them.
bool za_flatten(const Vec3& centre, const std::vector<Vec3>& ring, bool closed, std::array<int, 2> chain_split,
                std::vector<Vec2>& z, bool open_as_is = false);

// Twice the signed area of (p, q, r) in the plane.
inline double orient2d(const Vec2& p, const Vec2& q, const Vec2& r) {
  return (q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x());
}

// Barycentric coordinates of p in (a, b, c); false for a degenerate triangle.
inline bool barycentric(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, Eigen::Vector3d& w) {
  const double area = orient2d(a, b, c);
  if (!(std::abs(area) > 0)) return false;
  w[0] = orient2d(p, b, c) / area;
  w[1] = orient2d(a, p, c) / area;
  w[2] = 1.0 - w[0] - w[1];
  return true;
}

}  // namespace ecmaps
