// remesh: subdivision connectivity over the base domain (paper §4, Fig. 11).
//
//   n = 2^levels; every base face becomes the lattice of barycentric points
//   (i/n, j/n) and its n^2 small triangles; base vertices and the n-1 points
//   of every base edge are shared, so the result is watertight where the base
//   is, with 4^levels times the base faces and the base's topology
//   each vertex: its parameter point (base face, barycentric) through the
//   inverse map onto the original surface
//   folds: faces turned against the surface mended by moving their vertices'
//   parameter points a little (untangle.h)
//   crease edges: the lattice edges along base edges that carry a feature
//   chain or a boundary, for loop_smooth
#pragma once

#include "ecmaps/inverse_map.h"
#include "ecmaps/loop_smooth.h"
#include "ecmaps/untangle.h"

namespace ecmaps {

// The remesh options' defaults and ranges (the single source: the bindings
// export them as remesh_defaults(), the API, CLI and panel read them).
struct RemeshOptions {
  static constexpr int kMaxLevels = 8, kMaxSmoothLevels = 4;
  int levels = 3;         // 1:4 splits of every base face
  const char* smooth = "none";  // "none" (on the surface), "limit" or "refine" (loop_smooth.h)
  int smooth_levels = 1;        // extra Loop levels of smooth="refine"
  bool untangle = true;         // mend folds by moving vertices in the parameter domain (untangle.h)
  bool fit = kFitByDefault;     // then, plain remeshes: the faces farthest from the original brought nearer (untangle.h);
                                // Loop limit and refine: control points fitted to the surface (loop_smooth.h)
  bool widen = kWidenByDefault; // with untangle, first: thin faces widened on the surface (untangle.h)
};

struct Remesh {
  std::vector<double> vertices;          // #V by 3, on the original surface
  std::vector<int32_t> faces;            // #F by 3
  std::vector<int32_t> vertex_face;      // #V: the parameter point of each vertex: base face (a lattice point
                                         // of a base edge: its first face; moved off the edge: the face it went into) ...
  std::vector<double> vertex_bary;       // #V by 3: ... and barycentrics in it
  std::vector<int32_t> crease_edges;     // #C by 2: edges along base feature / boundary edges
  std::vector<int32_t> corner_vertices;  // base vertices that end feature chains, and the extra corners (sorted)
  UntangleStats folds;                   // the folds found and mended (with limit: the limit's faces)
  // With refine_levels > 0: the remesh on the surface that was refined (as
  // mended), the 4^refine_levels children of its face f being faces
  // f * 4^refine_levels onwards; empty otherwise.
  std::vector<double> control_vertices;
  std::vector<int32_t> control_faces;
  std::vector<int32_t> control_vertex_face;
  std::vector<double> control_vertex_bary;
};

// base_constraint_edges: #E by 2 base vertex pairs (features and boundaries).
// untangle: false keeps every vertex at its lattice point, folds and all.
// progress: polled under "remesh" (fraction: base faces laid out, then points
// located); a cancel throws CancelledError.
// limit (smooth="limit"): the vertices end at their Loop limit (loop_smooth.h,
// creases along crease_edges, corners at corner_vertices, which include
// extra_corners: the base's sharp chain turns), the limit's folds mended after the remesh's
// on the surface (untangle.h); vertex_face / vertex_bary stay the control
// points' parameter points. With refine_levels > 0 too (smooth="refine"), the
// remesh is refined that many Loop levels before the limit: vertices and
// faces are then the refined limit's (its folds mended by moving the control
// points), with vertex_face -1 and vertex_bary 0, the control mesh in the
// control_ fields, whose vertices crease_edges and corner_vertices name.
// refine_levels out of 0..kMaxSmoothLevels, or without limit: invalid_argument. index: the original's
// search tree for the mending, if the caller keeps one (untangle.h
// OriginalIndex). fit: with untangle and no limit, the mended remesh is
// fitted nearer the original (untangle.h); with limit, the control points are
// fitted to the points on the surface (loop_smooth.h kLimitFitSteps: the limit
// is that of the fitted points, the control_ fields keep the points on the
// surface); widen: with untangle, thin faces
// are first widened (untangle.h).
Remesh remesh(const ForwardMap& map, const InverseMap& inverse, int levels, const int32_t* base_constraint_edges,
              int64_t num_constraint_edges, bool untangle = RemeshOptions{}.untangle, const Progress& progress = {},
              bool limit = false, const std::vector<int32_t>& extra_corners = {}, const OriginalIndex* index = nullptr,
              int refine_levels = 0, bool fit = RemeshOptions{}.fit, bool widen = RemeshOptions{}.widen);

}  // namespace ecmaps
