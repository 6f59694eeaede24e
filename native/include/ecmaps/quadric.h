// quadric: Garland-Heckbert error quadrics (paper §2.2, after Garland and
// Heckbert 1997). Each vertex sums the area-weighted planes of its faces, plus
// for every constraint edge (feature or boundary) a plane through the edge and
// perpendicular to its face, so that collapses are drawn along the features.
// Q(p) = p^T A p + 2 b.p + c. The collapse position V* = a + t (b - a)
// minimises Q_a + Q_b along the segment, t in [0, 1].
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

struct Quadric {
  // Upper triangle of A (xx, xy, xz, yy, yz, zz), then b and c.
  double a[6] = {0, 0, 0, 0, 0, 0};
  double b[3] = {0, 0, 0};
  double c = 0;

  static Quadric plane(const Vec3& n, double d, double weight);  // weight (n.p + d)^2
  Quadric& operator+=(const Quadric& q);
  double error(const Vec3& p) const;
  // The t in [0, 1] minimising error(p0 + t (p1 - p0)).
  double best_ratio(const Vec3& p0, const Vec3& p1) const;
};

// One quadric per vertex of the input, with constraint planes weighted by
// constraint_weight (relative to the squared edge length).
std::vector<Quadric> vertex_quadrics(const MeshView& mesh,
                                     const std::vector<std::vector<int32_t>>& constraint_neighbours,
                                     double constraint_weight, const Progress& progress = {});

}  // namespace ecmaps
