// overlay: the stored map as an exact piecewise-linear bijection (paper §3
// step 1: the cross points of the original edges on the base edges; issue #15).
//
// The forward map stores one point of the base per original vertex. Reading a
// triangle whose corners lie in different base faces as a straight triangle in
// some chart is not consistent: its edge is straight in that chart and lands
// elsewhere on the base than the same edge read straight in its neighbour's
// chart, so neighbouring images overlap or leave gaps. The overlay fixes every
// original edge once, as the polyline through its cross points (the edge
// classification's: the base edge and the exact position on it, and the exact
// parameter along the original edge), straight inside each base face. Every
// original triangle whose pieces all lie around one base vertex c is then a
// polygon in c's z^a chart (its corners and its edges' cross points), cut into
// a fan of pieces from a centre:
//
//   the centre is the chart's origin when the polygon winds around it (a base
//     vertex inside the triangle: the triangle's point there is where the fan
//     from the corners' centroid puts the origin), else the corners' centroid,
//     else the polygon vertices' centroid
//   a polygon whose fan turns over from every centre and chart is not laid out
//
// The cross points on each base edge are first put in the order in which the
// original triangles pass along it (each triangle's two cross points are
// neighbours there), where they form one such chain: taken edge by edge in
// different unfoldings, two edges from one vertex could cross in the wrong
// order and turn that triangle's polygon over.
//
// Two triangles sharing an edge give it the same points on the base with the
// same parameters, in whichever charts they lie, so the pieces tile the base:
// every parameter point lies in one piece, found by point location, and maps
// linearly to the original triangle. A triangle with all corners in one base
// face is a straight triangle there (no pieces: the inverse map's flat images).
#pragma once

#include <array>

#include "ecmaps/forward_map.h"

namespace ecmaps {

class BaseCharts;           // base_charts.h
struct EdgeClassification;  // edge_classification.h

// One triangle of the common subdivision, in the chart of base vertex `chart`.
struct OverlayPiece {
  int32_t triangle;                      // the original triangle it is part of
  int32_t chart;                         // the base vertex whose z^a chart holds z
  std::array<Vec2, 3> z;                 // its corners in that chart (counter-clockwise)
  std::array<Eigen::Vector3d, 3> bary;   // the same corners on the original triangle
};

struct Overlay {
  std::vector<OverlayPiece> pieces;
  // Per original triangle: the base vertex whose chart holds its pieces, or
  // kFlat (all corners in one base face), or kNotLaidOut.
  static constexpr int32_t kFlat = -1, kNotLaidOut = -2;
  std::vector<int32_t> chart_of_triangle;
  // Per base vertex: the original triangle and barycentrics the overlay puts
  // it at when an original triangle winds around it (face -1: none does).
  std::vector<SurfacePoint> base_vertex_point;
  int64_t flat = 0, laid_out = 0, not_laid_out = 0;
  int64_t reordered = 0;  // cross points moved along their base edge into the order the triangles pass it
};

// On `threads` cores (0: every core); the result is the same for any number.
Overlay build_overlay(const ForwardMap& map, const BaseCharts& charts, const EdgeClassification& ec,
                      const Progress& progress = {}, const char* stage = "overlay", int threads = 0);

}  // namespace ecmaps
