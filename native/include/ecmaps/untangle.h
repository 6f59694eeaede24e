// untangle: remesh faces turned against the original surface, mended by
// moving remesh vertices in the parameter domain (issue #15 item 3; past the
// paper, whose §4 remesh takes the lattice points as they are).
//
//   folded   a face whose normal opposes that of the original triangle
//            closest to its centroid (the judge of docs/BENCHMARKS.md; of
//            any triangle as close, where the closest point is on an edge),
//            or that has no area; the closest triangles come from Eigen's
//            KdBVH of the original triangles, searched no farther than the
//            face's nearest corner, which lies on the surface
//   moves    each vertex of a folded face, in vertex order, tried at
//            parameter points around its own, up to 0.75 of a lattice step:
//            an inner lattice point within its base face; a point of a base
//            edge along that edge and, unless the edge is a crease (feature
//            or boundary: on_crease), into either of its faces, whose point
//            it then is; base vertices stay; each point is taken onto the
//            surface through the inverse map, so every vertex stays exactly
//            on the original surface at its parameter point
//   kept     the point that leaves the fewest of the vertex's faces folded,
//            if fewer than before and none of them newly folded (ties: the
//            largest smallest angle): a move only mends, so no face that the
//            lattice left unfolded ends folded
//   rounds   until a round moves nothing; then rounds that also try the
//            rings around the folded faces (a fold that its own corners
//            cannot mend, mended by a neighbour), until one moves nothing,
//            at most kMaxRounds in all; last, each pair of corners of a face
//            still folded, moved together (a base vertex and two points of
//            a base edge, which no one of them mends alone); where folds
//            are left, all of it again with moves up to 1.25 lattice steps
//            (the Loop limit takes those from the start), again while that
//            moves anything
//   widen    first, the corners of faces with an angle under 20 degrees,
//            moved the same ways to where their faces' smallest angle is
//            largest, when no face newly folds and no face comes farther
//            from the original than half the remesh's largest distance (or
//            its own): a lattice inherits its base face's shape, and a base
//            cap or needle made 64 thin faces (the remesh on the surface;
//            with smooth="limit" the limit; with "refine" the control mesh)
//   fit      then (plain remeshes: no limit) the corners of the faces
//            farthest from the original (their samples' distance to it, or
//            the distance to them of the original vertices nearest them),
//            moved the same ways to where their faces' largest such
//            distance is least, when no face newly
//            folds and no angle falls under 20 degrees (or its faces'
//            smallest): chords across creases and sharp bends follow them
//            (issue #15 item 4)
//
// The faces are the remesh's (subdivision connectivity is kept); only
// positions and parameter points change, and only where a face was thin,
// folded or farthest from the original.
// A point moved off a base edge lies outside the base face of the remesh
// faces on the edge's other side (api._corner_bary reads it there).
#pragma once

#include "ecmaps/inverse_map.h"
#include "ecmaps/loop_smooth.h"

namespace ecmaps {

// The progress stage of the remesh and its mending (remesh.h, untangle()).
constexpr const char* kRemeshStage = "remesh";
// Whether plain remeshes are fitted by default (untangle(): fit; the single
// source of RemeshOptions::fit).
constexpr bool kFitByDefault = true;
// Whether thin faces are widened by default (untangle(): widen; the single
// source of RemeshOptions::widen).
constexpr bool kWidenByDefault = true;

// The original triangles as the judge searches them: Eigen's KdBVH of their
// bounding boxes, and their normals. It depends on the original mesh alone,
// so whoever remeshes one map again and again builds it once (the bindings
// keep one per inverse map); untangle() builds its own when given none.
class OriginalIndex {
 public:
  explicit OriginalIndex(const MeshView& original);
  ~OriginalIndex();
  OriginalIndex(const OriginalIndex&) = delete;
  OriginalIndex& operator=(const OriginalIndex&) = delete;
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

struct UntangleStats {
  int64_t folded_before = 0;   // faces folded as the lattice gave them
  int64_t folded_after = 0;    // faces still folded
  int64_t vertices_moved = 0;  // moves kept
  int64_t vertices_widened = 0; // moves kept that widen the smallest angle of thin faces (before the mending)
  int64_t vertices_fitted = 0; // moves kept that bring the remesh nearer the original (plain remeshes)
};

// vertices (#V by 3), faces (#F by 3), vertex_face / vertex_bary (the
// parameter points) of a remesh with 2^levels lattice steps per base edge,
// and home: the original triangle each vertex lies in (inverse.locate);
// positions, parameter points and homes are updated in place. on_crease: the
// vertices that must stay on their base edge. The folds are found on
// inverse.threads() cores; progress is polled under "remesh" (a cancel
// throws CancelledError, the arrays half mended).
//
// limit (smooth="limit", the remesh's LoopLimit): after the remesh on the
// surface, the faces of its Loop limit are judged and mended the same way (a
// move of a vertex moves the limit points near it by their shares,
// LoopLimit::influence), with the same search tree; limit_positions: the
// limit of the vertices as they end (#V by 3). With a refining LoopLimit
// (smooth="refine": limit->levels() > 0) the faces judged are the refined
// limit's (limit->faces(), 4^levels per remesh face, after it), a folded one
// offering its remesh face's corners for moves, and limit_positions are the
// refined limit's points. The counts are then the limit's, the moves both
// passes'. fit (plain remeshes only; no effect with a limit): the fit
// stage after the mending; folded_after counts the folds left after it.
// widen: thin faces widened before the mending.
UntangleStats untangle(const ForwardMap& map, const InverseMap& inverse, int levels, std::vector<double>& vertices,
                       const std::vector<int32_t>& faces, std::vector<int32_t>& vertex_face,
                       std::vector<double>& vertex_bary, std::vector<int32_t>& home, const std::vector<char>& on_crease,
                       const Progress& progress = {}, const LoopLimit* limit = nullptr,
                       std::vector<double>* limit_positions = nullptr, const OriginalIndex* index = nullptr,
                       bool fit = kFitByDefault, bool widen = kWidenByDefault);

}  // namespace ecmaps
