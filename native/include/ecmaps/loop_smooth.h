// loop_smooth: Loop subdivision through OpenSubdiv (paper §4, Figs. 11-12).
// The only stage that includes OpenSubdiv.
//
//   topology refiner (Sdc::SCHEME_LOOP, boundaries EDGE_ONLY)
//   crease edges: infinitely sharp (sharpness 10); their ends at corners are corners
//   refine uniformly R levels, interpolate positions level by level
//   optionally move every vertex of the last level to its Loop limit position
#pragma once

#include <memory>
#include <utility>

#include "ecmaps/common.h"

namespace ecmaps {

struct LoopOptions {
  int levels = 1;                               // uniform refinement levels (0: none)
  bool limit = false;                           // replace positions by Loop limit positions
  std::vector<std::array<int32_t, 2>> creases;  // infinitely sharp edges (features)
  std::vector<int32_t> corners;                 // infinitely sharp vertices
};

struct LoopResult {
  std::vector<double> vertices;  // #V by 3
  std::vector<int32_t> faces;    // #F by 3
};

LoopResult loop_subdivide(const MeshView& mesh, const LoopOptions& options);

// Steps of fitting a limit's control points to the points they stand for
// (LoopLimit's fit_steps): the limit shrinks away from the surface its
// control points lie on (by (I - L) S for limit masks L and points S), each
// step takes it back by what it still misses (C += S - L C), so one step
// leaves (I - L)^2 S: the shrinking where the surface curves (I - L small) is
// nearly gone, while the lattice's saw-tooth (I - L up to 3/4) is still
// mostly smoothed. Blender's judge at 300 base faces and 3 levels (before the
// mending judged the fitted limit): Hausdorff distance fandisk 0.338 -> 0.204,
// knot1 0.381 -> 0.274, mesh_with_border 0.121 -> 0.086% of the diagonal,
// one refine level knot1 0.288 -> 0.141; two steps gained a tenth as much
// again and folded more (cow 133 -> 321 before mending).
constexpr int kLimitFitSteps = 1;

// The Loop limit of a control mesh (smooth="limit"), or of its uniform
// refinement by refine_levels (smooth="refine"), kept for repeated use:
// limit points are linear in the control points, so moving one control point
// moves the limit points near it by fixed shares of its move (untangle.h
// mends the limit's folds with them). With fit_steps > 0 the points given
// are where the limit should pass at the control vertices (the remesh on the
// surface): the control points are fitted to them first (kLimitFitSteps), a
// linear map too, so influence() stays exact (over two rings instead of one).
class LoopLimit {
 public:
  // options.levels and .limit are not read.
  LoopLimit(const MeshView& control, const LoopOptions& options, int refine_levels = 0, int fit_steps = 0);
  ~LoopLimit();
  // The limit points of the last level (#points by 3), as loop_subdivide's
  // with limit, for control points #V by 3 (with fit_steps: of fitted(points)).
  std::vector<double> positions(const std::vector<double>& points) const;
  // The control points whose limit positions() gives: points itself without fit_steps.
  std::vector<double> fitted(const std::vector<double>& points) const;
  const std::vector<int32_t>& faces() const;  // the last level's faces (#F * 4^levels by 3)
  int levels() const;
  // The limit points that control point v moves, each with its share of the move.
  std::vector<std::pair<int32_t, double>> influence(int32_t v) const;

 private:
  std::vector<std::pair<int32_t, double>> control_influence(int32_t v) const;  // the control points' own limit
  std::vector<std::pair<int32_t, double>> refined_influence(int32_t v) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ecmaps
