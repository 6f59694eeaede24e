// backmap: each base vertex on the original surface (paper §3, steps 2-3).
//
//   a base vertex that is an original vertex (kept by half-edge collapses) maps
//       to itself exactly
//   any other (a new vertex V*): flatten its base 1-ring with z^a, place there
//       every original triangle with a corner in the ring's faces, and locate
//       the origin among them: that triangle and barycentrics
//
// This is the exact point location that the paper's intersection-area test
// approximates; the area test itself is not implemented yet.
#pragma once

#include "ecmaps/inverse_map.h"

namespace ecmaps {

struct BackmapStats {
  int64_t original_vertices = 0;  // base vertices that are original vertices
  int64_t located = 0;            // new base vertices located inside an image
  int64_t nearest = 0;            // new base vertices that took the nearest image
};

std::vector<SurfacePoint> backmap(const ForwardMap& map, BackmapStats& stats);

}  // namespace ecmaps
