// parameterize: the whole forward pipeline of the paper (§2), stage by stage:
//
//   validate -> features -> quadric -> hierarchy (with surface_map at every
//   collapse) -> compact base mesh + per-original-vertex (base face, barycentric)
//
// The result keeps provenance: which original vertex each base vertex still is
// (half-edge collapses keep original vertices), and the constraint edges of
// the base (the images of the feature chains and boundary loops).
#pragma once

#include "ecmaps/features.h"
#include "ecmaps/fold_check.h"
#include "ecmaps/hierarchy.h"
#include "ecmaps/metrics.h"
#include "ecmaps/validate.h"

namespace ecmaps {

// The single source of every option default: the bindings export a default
// ParameterizeOptions (parameterize_defaults()), and the Python API, the
// command line and the Blender panel read their defaults from there.
struct ParameterizeOptions {
  // Passes of relax.h with each scheme when relax_passes is kSchemeDefault: the
  // vertex-removal baseline stays MAPS's own (every base vertex an original one).
  static constexpr int kSchemeDefault = -1;
  static constexpr int kRelaxEdgeCollapse = 3, kRelaxVertexRemoval = 0;

  int64_t target_faces = -1;  // base face count to reach; < 0: use ratio
  double ratio = 0.01;        // target as a fraction of the input faces when target_faces < 0
  FeatureOptions features;    // feature edges, and the dihedral feature angle (kOff by default)
  double corner_angle_degrees = 80.0;     // chains turning more keep the vertex (HierarchyOptions); kOff: off
  // Boundary vertices stay while the boundary without them would pass farther
  // than this share of the target's base edge length (an equilateral
  // triangle's, of the mean base face area) from them, or than twice the
  // interior's collapse error once that is larger (HierarchyOptions::
  // boundary_reach, hierarchy.cpp); 0: off. Measured on blobby_3cc at 300 base
  // faces (fixed reach): 0.08 / 0.10 / 0.12 / 0.15 / 0.20 / off give a remesh
  // Hausdorff of 0.15 / 0.16 / 0.18 / 0.23 / 0.34 / 0.55% of the diagonal,
  // 3.5 / 1.3 / 0.8 / 1.2 / 1.1 / 0.5% of its triangles under 10 degrees.
  double boundary_deviation = 0.12;
  int relax_passes = kSchemeDefault;      // passes of relax.h over the base (0: the base as the collapses left it)
  double shape_weight = 1.0;              // weight of the triangle-shape term in the priority
  double constraint_weight = 10.0;        // weight of feature and boundary planes in the quadrics
  double max_normal_turn_degrees = 90.0;  // a collapsed triangle may turn its normal by at most this
  bool debug_checks = false;              // check all invariants after every collapse (tests only)
  Scheme scheme = Scheme::EdgeCollapse;   // or the MAPS baseline, VertexRemoval (vertex_removal.h)
  int max_valence = 12;                   // vertex removal: holes up to this size rate every triangulation
  int threads = 0;  // threads for the hierarchy and fold_check; 0: every core. The result is the same for any number.
  // The exact fold check (fold_check.h) at every change for every image from
  // the first build on, instead of only in the rounds that follow folds
  // (parameterize.cpp; slower: for tests and for comparison).
  bool exact_every_change = false;

  int relax_passes_for_scheme() const {
    if (relax_passes != kSchemeDefault) return relax_passes;
    return scheme == Scheme::EdgeCollapse ? kRelaxEdgeCollapse : kRelaxVertexRemoval;
  }
};

struct ParameterizeStats {
  int64_t input_vertices = 0, input_faces = 0, unreferenced_vertices = 0;
  int64_t target_faces = 0, base_faces = 0, base_vertices = 0;
  bool target_reached = false;
  std::vector<std::string> warnings;
  std::vector<LevelStats> levels;
  int64_t feature_edges = 0, boundary_edges = 0, corners = 0;
  bool released_turn_corners = false;  // sharp chain turns were given up to reach the target
  bool released_boundary_reach = false;  // straying boundaries were given up to reach the target
  int64_t relax_moves = 0, relax_refused = 0;  // relax.h
  int64_t relax_flips = 0, relax_flips_refused = 0;
  int64_t orientation_checks = 0, orientation_unplaced = 0, snapped_points = 0;
  // The exact check of the final map (fold_check.h): original triangles whose
  // image folds where it is laid out, and those whose corners are too far
  // apart on the base to lay out (both 0 for a bijective map).
  int64_t inverted_images = 0, unplaced_images = 0;
  FoldCheck folds;
  // The collapses' own test in space (surface_map.h image_orientation): images
  // facing against the summed normals of their base faces, and images with no
  // reliable normal. A heuristic, kept as a diagnostic and for the fuzzer.
  int64_t images_against_normals = 0, images_without_normal = 0;
  // Collapses mapped through the paper's two z^a charts, and through the joint
  // chart of the merged ring (the fallback of docs/DESIGN.md decision 1).
  int64_t two_chart_collapses = 0, joint_chart_collapses = 0, projected_chart_collapses = 0;
  int64_t removals = 0;  // vertex removals (scheme VertexRemoval)
  // Collapses, removals and relocations refused because an image they moved
  // read folded by the exact check (fold_check.h) on the working mesh.
  int64_t exact_refusals = 0;
  // Builds of the base done again because the final check found folds, with
  // the exact check at every change for the images around them (the last
  // round: for every image), and how many original faces it watched.
  int64_t fold_rounds = 0, watched_faces = 0;
  Topology input_topology, base_topology;
  TriangleQuality base_quality;
  Distortion distortion;  // of the map from the original onto the base (metrics.h)
  std::vector<std::pair<std::string, double>> seconds;  // per stage
};

struct Parameterization {
  std::vector<double> base_vertices;           // #Vb by 3
  std::vector<int32_t> base_faces;             // #Fb by 3
  std::vector<int32_t> base_vertex_origin;     // #Vb: the original vertex it is, or -1 (a new vertex V*)
  std::vector<int32_t> base_constraint_edges;  // #E by 2: base edges that carry a feature or boundary
  std::vector<int32_t> base_corners;           // base vertices where chains meet, end or turn sharply
  std::vector<int32_t> vertex_face;            // #V: base face of each original vertex, -1 if unreferenced
  std::vector<double> vertex_bary;             // #V by 3: barycentrics in that face's corner order
  std::vector<uint8_t> vertex_kind;            // #V: VertexKind of each original vertex
  ParameterizeStats stats;
};

Parameterization parameterize(const MeshView& mesh, const ParameterizeOptions& options,
                              const Progress& progress = Progress());

}  // namespace ecmaps
