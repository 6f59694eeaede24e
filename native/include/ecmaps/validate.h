// validate: checks that an input is a manifold, consistently oriented triangle
// mesh before any stage touches it, and names every defect it finds.
//
//   for each check in order (empty, index range, NaN/Inf, degenerate face,
//   duplicate face, non-manifold edge, orientation, non-manifold vertex):
//       collect the offending elements
//       if any: throw InvalidMeshError("<defect>: <count> ... (first: ...)")
//
// Unreferenced vertices are not a defect: they are counted and ignored.
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

struct ValidationReport {
  int64_t unreferenced_vertices = 0;
  int64_t boundary_edges = 0;
  double bbox_diagonal = 0.0;  // of the referenced vertices
};

// Throws InvalidMeshError naming the first defect class found.
ValidationReport validate(const MeshView& mesh);

}  // namespace ecmaps
