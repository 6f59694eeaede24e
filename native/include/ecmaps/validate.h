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

#include <algorithm>

#include "ecmaps/common.h"

namespace ecmaps {

// The sizes (bounding box diagonal) a mesh may have: validate() refuses any
// other ("coordinate scale"), since the collapse error, a 4th power of the
// size, would overflow or underflow a double.
constexpr double kMinDiagonal = 1e-60, kMaxDiagonal = 1e60;

struct ValidationReport {
  int64_t unreferenced_vertices = 0;
  int64_t boundary_edges = 0;
  double bbox_diagonal = 0.0;  // of the referenced vertices
};

// Every offending element of every defect class (for a user to select them):
// per class its name as the message starts, what the indices are ("faces",
// "vertices" or "edges": then pairs), and all of them.
struct Defect {
  std::string name, elements;
  std::vector<int64_t> indices;
};

// Throws InvalidMeshError naming the first defect class found; with `all`,
// collects every class instead (past an out-of-range index nothing more can
// be checked) and throws nothing for them.
ValidationReport validate(const MeshView& mesh, const Progress& progress = {}, std::vector<Defect>* all = nullptr);

// The first checks only (empty, size, index range, NaN/Inf, overflow): the
// defects that repair() cannot mend either.
ValidationReport check_elements(const MeshView& mesh, const Progress& progress = {},
                                std::vector<Defect>* all = nullptr);

// A triangle with an area at the rounding level of its edges (scale-invariant,
// so long thin slivers are still accepted).
inline bool zero_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return !((b - a).cross(c - a).norm() > 1e-14 * longest2);
}

}  // namespace ecmaps
