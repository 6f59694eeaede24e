// repair: turns a defective triangle soup into a mesh that validate() accepts,
// on request only (the core never changes a mesh by itself). Not in the paper:
// the collapse hierarchy (§2) needs a consistently oriented 2-manifold.
//
//   1. merge vertices closer than tolerance x bounding-box diagonal
//      (exact duplicates first by sorting, then a grid of that cell size)
//   2. drop faces that are degenerate after merging (a repeated vertex, or an
//      area at the rounding level of their edges, as validate() judges) and
//      faces that repeat another face's vertices (the first one is kept)
//   3. split non-manifold edges and vertices: an edge with more than two
//      faces keeps one pair (opposite directions preferred), the others are
//      cut off it; then the faces around each vertex are grouped into fans
//      joined through shared, kept edges, and every fan past the first gets
//      its own copy of the vertex
//   4. orient each connected component consistently (breadth-first over the
//      manifold edges): closed components outward (positive volume), open
//      ones the way most of their faces already were
//   5. drop vertices no face uses
//
// Index-range and NaN/Inf defects are not repaired: they stay InvalidMeshError.
// What each step did is counted. The input is never modified.
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

struct RepairOptions {
  double merge_tolerance = 1e-6;  // relative to the bounding-box diagonal; 0: merge exact duplicates only
};

struct RepairReport {
  int64_t merged_vertices = 0;       // vertices merged into another one
  int64_t degenerate_faces = 0;      // faces dropped as degenerate (after merging)
  int64_t duplicate_faces = 0;       // faces dropped as repeats
  int64_t cut_edges = 0;             // non-manifold edges whose extra faces were cut off
  int64_t split_vertices = 0;        // vertex copies made to separate fans
  int64_t flipped_faces = 0;         // faces turned to orient their component
  int64_t components = 0;            // connected components of the result
  int64_t non_orientable = 0;        // components that cannot be oriented (left as they are)
  int64_t removed_vertices = 0;      // unreferenced vertices dropped
};

struct RepairedMesh {
  std::vector<double> vertices;        // n x 3
  std::vector<int32_t> faces;          // m x 3
  std::vector<int32_t> source_vertex;  // n: the input vertex each one comes from
  std::vector<int32_t> source_face;    // m: the input face each one comes from
  std::vector<int32_t> source_corner;  // m x 3: the input face's corner each corner is (0..2; a turned face swaps 1, 2)
  RepairReport report;
};

RepairedMesh repair(const MeshView& mesh, const RepairOptions& options);

}  // namespace ecmaps
