// backmap: each base vertex on the original surface (paper §3, steps 2-3).
//
//   a base vertex that is an original vertex (kept by half-edge collapses) maps
//       to itself exactly
//   any other (a new vertex V*): flatten its base 1-ring with z^a, place there
//       every original triangle with a corner in the ring's faces, and locate
//       the origin among them: that triangle and barycentrics.
//
// Those are the inverse map's charts, and the inverse map needs the answer
// itself (a parameter point on a base vertex is that vertex's point), so it
// locates its base vertices as it is built (inverse_map.h). The back-map is a
// reader of that result: backmap() takes an InverseMap and neither builds nor
// changes one, and its counts (BackmapStats) are made here, from how the
// inverse map says each vertex was found.
//
// area_test_backmap is the paper's own way (§3 steps 2-3): for each original
// face F, the cross points on its edges cut F's boundary into runs, one per
// base face; each run closed by the chord between its end cross points is an
// intersection set. When their areas sum to less than Area(F), the common base
// vertex of those faces lies in F, at the barycenter of the cross points. It is
// compared with the exact location, which is what the map uses. A base vertex
// that an original vertex maps onto exactly is placed at that vertex.
#pragma once

#include "ecmaps/edge_classification.h"
#include "ecmaps/inverse_map.h"

namespace ecmaps {

struct BackmapStats {
  int64_t original_vertices = 0;  // base vertices that are original vertices
  int64_t located = 0;            // new base vertices located inside an image
  int64_t nearest = 0;            // new base vertices that took the nearest image in their chart
  int64_t anywhere = 0;           // ... or, with none in their chart, the nearest anywhere
};

// Each base vertex's point on the original surface, read from the inverse map
// (which locates them as it is built; a caller without one builds it first).
std::vector<SurfacePoint> backmap(const InverseMap& inverse, BackmapStats& stats);

struct AreaTestStats {
  int64_t new_vertices = 0;  // base vertices that are not original vertices
  int64_t found = 0;         // ... that the area test placed in some original face
  int64_t agree = 0;         // ... in the same original face as the exact location
  int64_t disagree = 0;      // ... elsewhere (the exact result is kept)
  int64_t claims = 0;        // original faces that claimed a base vertex
  std::vector<int32_t> face;  // per base vertex: the original face that claimed it, or -1
};
AreaTestStats area_test_backmap(const ForwardMap& map, const EdgeClassification& ec,
                                const std::vector<SurfacePoint>& exact);

}  // namespace ecmaps
