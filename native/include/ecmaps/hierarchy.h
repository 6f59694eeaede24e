// hierarchy: level-by-level edge collapse into the base domain (paper §2.2).
//
//   while faces > target:                         # one level
//       rank every removable edge once: quadric error at V* + shape term
//       for edges in priority order:
//           skip if an end is locked (it is in a related edge R_e of a collapse)
//           try the collapse with its atomic mapping (surface_map); count refusals
//           on success: lock the closed 1-ring of V* (R_e), Q(V*) = Q(a) + Q(b)
//       stop when a level collapses nothing (the topology allows no smaller base)
//
// Each level runs as the named passes of level_passes.h (list, rank, sort,
// perform), the same for vertex removal; a big level performs in parts, on
// every core (docs/DESIGN.md decision 14).
//
// Collapse rules by vertex kind (features.h; §2.5 and docs/DESIGN.md decision 7):
//   interior - interior          full collapse, V* at the quadric's best ratio
//   interior - chain/corner      half-edge collapse into the chain/corner end
//   chain - chain, along chain   half-edge collapse into the better end
//   corner - chain, along chain  half-edge collapse into the corner
//   anything else                refused (feature_rule): corners never move and
//                                chains only shorten along themselves
#pragma once

#include "ecmaps/quadric.h"
#include "ecmaps/surface_map.h"

namespace ecmaps {

enum class Scheme { EdgeCollapse, VertexRemoval };

// Filled by parameterize() from ParameterizeOptions (parameterize.h), the one
// source of the defaults; the members here start neutral, not at defaults.
struct HierarchyOptions {
  // corner_turn_cos when the sharp-turn rule is off: below every cosine.
  static constexpr double kNoTurnRule = -2.0;

  Scheme scheme = Scheme::EdgeCollapse;  // VertexRemoval: the MAPS baseline (vertex_removal.h)
  int max_valence = 3;                   // vertex removal: rate every triangulation of holes up to this size
  int64_t target_faces = 0;     // stop once the working mesh has at most this many faces
  double shape_weight = 0.0;    // weight of the triangle-shape term against the quadric error
  double min_normal_cos = 0.0;  // a collapsed triangle may turn its normal by at most acos() of this
  // A chain vertex where its chain (feature or boundary) turns by more than
  // acos() of this, between its chain neighbours of the moment, is kept as a
  // corner, so the base keeps a square patch's corners and sharp feature bends.
  // Measured at the current level's scale, so the zigzag of a ragged boundary
  // (sharp only between neighbouring original vertices) goes.
  double corner_turn_cos = kNoTurnRule;
  // A boundary vertex is kept while the boundary without it (the segment
  // between its boundary neighbours of the moment) would pass farther than
  // this from it, so that the base follows a ragged boundary where a remesh of
  // it would cut the surface off (parameterize() sets it from
  // ParameterizeOptions::boundary_deviation; each level raises it to twice
  // the interior's collapse error when that is larger). INFINITY: off.
  double boundary_reach = INFINITY;
  bool debug_checks = false;    // check every invariant after every collapse (slow; for tests; one thread)
  int threads = 1;              // for ranking and for the parts of a level (the result does not depend on it)
  int max_levels = 1000;        // a safety bound; real meshes need a few dozen
};

struct LevelStats {
  int64_t faces_before = 0, faces_after = 0;
  int64_t candidates = 0;  // candidates listed: edges (vertex removal: live vertices)
  int64_t collapses = 0, half_collapses = 0;  // edge collapses (half-edge ones among them)
  int64_t removals = 0;                        // vertex removals (scheme VertexRemoval)
  int64_t half_collapse_retries = 0;  // full collapses refused, then done as half-edge collapses
  int64_t part_collapses = 0;  // collapses done in the level's parallel phase (docs/DESIGN.md decision 14)
  int64_t deferred = 0;  // candidates left to the level's sequential pass (between parts, or deferred by one)
  int64_t reused_refusals = 0;  // of the refusals: moves refused before whose region had not changed, not tried again
  int64_t triangulations_rated = 0;   // vertex removal: hole triangulations scored
  int64_t greedy_holes = 0;           // vertex removal: holes above the valence cap, cut greedily
  std::array<int64_t, int(Refusal::Count)> refusals{};
  // Over the level's full collapses: how far V* lies from the planes of its
  // quadric (RMS, sqrt(Q(V*) / total weight)), summed, and how many.
  double interior_error_sum = 0;
  int64_t interior_errors = 0;
  double seconds = 0;
  // Where those seconds went: listing the level's edges, ranking (planning)
  // the candidates, sorting them, the parallel phase in parts, and the
  // candidates tried one by one in priority order (vertex removal: ranking,
  // sorting, and its removals, all in the last).
  struct Phases {
    double list = 0, rank = 0, sort = 0, parts = 0, sequential = 0;
  } phase_seconds;
};

struct HierarchyResult {
  std::vector<LevelStats> levels;
  bool target_reached = false;
  bool released_turn_corners = false;  // the corner_turn_cos rule was given up to reach the target
  bool released_boundary_reach = false;  // the boundary_reach rule was given up to reach the target
};

// Whether chain vertex v turns sharply (options.corner_turn_cos) between its
// chain neighbours in the working mesh; false for any other vertex.
bool sharp_chain_turn(const CollapseMesh& mesh, const SurfaceMap& map, int32_t v, double corner_turn_cos);

// Whether boundary vertex v lies farther than `reach` from the segment between
// its boundary neighbours in the working mesh; false for any other vertex.
bool boundary_strays(const CollapseMesh& mesh, const SurfaceMap& map, int32_t v, double reach);

// Why chain vertex v stays for now (Refusal::None: it may go): a sharp turn
// (SharpTurn) or a boundary that would stray (BoundaryReach), by the options
// of the moment.
Refusal kept_chain_vertex(const CollapseMesh& mesh, const SurfaceMap& map, int32_t v, const HierarchyOptions& options);

HierarchyResult build_hierarchy(CollapseMesh& mesh, SurfaceMap& map, std::vector<Quadric>& quadrics,
                                const HierarchyOptions& options, double bbox_diagonal, const Progress& progress);

// Throws std::logic_error naming the first broken invariant: a non-manifold
// vertex, a changed Euler characteristic, or a point without a valid location.
void check_invariants(const CollapseMesh& mesh, const SurfaceMap& map, int64_t euler_characteristic);
int64_t euler_characteristic(const CollapseMesh& mesh);

}  // namespace ecmaps
