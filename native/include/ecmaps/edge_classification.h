// edge_classification: the cross sequence of every original edge over the base
// faces (paper §2.4), and its cross points (§3, step 1).
//
//   for each original edge E = (Vi, Vj), Vi in base face Fi and Vj in Fj:
//     1. Fi == Fj                         -> (Fi)
//     2. Fi, Fj share an edge             -> (Fi, Fj)
//     3. Fi, Fj share only a vertex V     -> the way around V with the smaller
//                                            sum of angles theta(F, V)
//     4. no common vertex                 -> (Fi, F1, F2, Fj), F1 ~ Fi, F2 ~ Fj,
//                                            F1 and F2 adjacent
//     none of these                       -> traced through the unfolded faces
//   (the side of a vertex is taken in its z^a chart, base_charts.h, the one
//    the inverse map's images lie in, so cases 2 and 3 may go round it the
//    other way)
//   cross points: where E meets the base edge between consecutive faces;
//     n = 2: from the hinge map of the two faces; n > 2: E divided equally
//     (how far that lies from the exact crossing is measured)
//   exact crossings (s on the base edge, t_exact on E; the overlay's, overlay.h):
//     where E's straight image crosses, in the chart of a vertex that all the
//     faces hold: case 3, the vertex they go round; case 2, the end of the
//     shared edge that one of E's triangles can only lie in, else the smaller
//     id (the chart the overlay reads such a triangle in); where the segment
//     misses a base edge there, in the hinge or the unfolding of the sequence
//   (an original vertex on a base vertex is read in the face its sequence
//    starts or ends in, all its weight on that corner)
#pragma once

#include "ecmaps/forward_map.h"

namespace ecmaps {

class BaseCharts;  // base_charts.h

enum class CrossCase : uint8_t {
  SameFace = 1,
  SharedEdge = 2,
  SharedVertex = 3,
  FourFaces = 4,
  Traced = 5,
  Failed = 6
};

// One crossing of an original edge with a base edge.
struct CrossPoint {
  int32_t edge;            // index into EdgeClassification::edges
  double t;                // position on the original edge, from its first vertex (paper's rule)
  double t_exact;          // ... where the unfolded straight edge crosses (the overlay's, overlay.h)
  int32_t base_u, base_v;  // the base edge crossed, base_u < base_v
  double s;                // position on the base edge from base_u (the exact crossing, above)
};

struct EdgeClassification {
  std::vector<std::array<int32_t, 2>> edges;  // original edges (i < j)
  std::vector<CrossCase> cases;
  std::vector<int64_t> sequence_start;  // CSR into sequence_faces, one run per edge
  std::vector<int32_t> sequence_faces;
  std::vector<CrossPoint> cross_points;
  int64_t case_count[7] = {0, 0, 0, 0, 0, 0, 0};
  // Equal division vs the exact crossing, in units of the bounding-box diagonal.
  double division_deviation_mean = 0, division_deviation_max = 0;
  int64_t divided_points = 0;
  // Edges between faces sharing a base edge that the z^a chart of one of its
  // ends sends round that vertex instead (counted in case 3).
  int64_t rerouted = 0;
};

EdgeClassification classify_edges(const ForwardMap& map);
// The same in charts already built for map.base (an InverseMap's base_charts());
// polls progress under `stage` (a cancel throws CancelledError). On `threads`
// cores (0: every core); the result is the same for any number.
EdgeClassification classify_edges(const ForwardMap& map, const BaseCharts& charts, const Progress& progress = {},
                                  const char* stage = "edge classification", int threads = 0);

// One polyline per base edge drawn on the original surface: from the base
// vertex's back-mapped point, through the cross points on that edge in order,
// to the other end. base_points: backmap() of the same map's inverse map.
struct BaseEdgeCurve {
  int32_t u, v;
  std::vector<Vec3> points;
  std::vector<int32_t> via_edge;  // per point: the original edge it lies on (-1 at the two ends)
  std::vector<double> via_t;      // ... and where on it, from the edge's first vertex
};
std::vector<BaseEdgeCurve> base_edge_curves(const ForwardMap& map, const EdgeClassification& ec,
                                            const std::vector<SurfacePoint>& base_points);

}  // namespace ecmaps
