// vertex_removal: the MAPS/GSP baseline's hole triangulation (Lee et al. 1998,
// the comparison of the paper's §1 and §4.1). Removing a vertex leaves a hole
// bounded by its 1-ring; MAPS rates the triangulations of that hole, whose
// number grows like the Catalan numbers: a convex n-gon has Catalan(n - 2).
//
//   triangulations(n): every triangulation of the polygon 0..n-1, by the
//       recursion on the triangle (0, k, n-1) that holds the edge (0, n-1)
//   best_triangulation: the lowest-scoring one up to a valence cap; above it a
//       greedy ear cutting (the best-scoring ear first), as documented here
//
// The scheme (scheme="vertex_removal" in parameterize) runs in the same
// framework as edge collapse: the same levels and independent sets, the z^a
// chart of the removed vertex's 1-ring, the same point location, refusals and
// orientation check (SurfaceMap::try_remove), features and boundaries:
//
//   while faces > target:                         # one level
//       rank the removable vertices once (MAPS): area of the star / the
//           level's largest + curvature (angle defect) / the level's largest
//       for vertices in priority order, skipping locked ones:
//           flatten the 1-ring (z^a); rate the hole's triangulations by shape
//               (1 - quality) x shape_weight + distance of v to the triangle's
//               plane / diagonal, a triangle turned over in the chart forbidden;
//               a chain a - v - b keeps the edge (a, b): two holes
//           try the removal; on success lock the ring
//       stop when a level removes nothing
//
// Corners never go; a boundary vertex is a chain vertex whose hole closes
// along the boundary.
#pragma once

#include <functional>

#include "ecmaps/hierarchy.h"

namespace ecmaps {

using Triangulation = std::vector<std::array<int, 3>>;  // corners are polygon positions, counter-clockwise

// Every triangulation of the convex polygon 0..n-1 (n >= 3), in a fixed order.
std::vector<Triangulation> triangulations(int n);

// Catalan(k) = (2k)! / ((k + 1)! k!), exactly, for k <= 33.
int64_t catalan(int k);

struct TriangulationChoice {
  Triangulation triangles;
  double score = 0;
  int64_t rated = 0;    // triangulations scored
  bool greedy = false;  // above the cap: ear cutting
};

// The triangulation of the hole 0..n-1 with the least total score, where
// score(a, b, c) rates one triangle (lower is better; +inf forbids it).
// Up to max_valence all are rated (MAPS); above it, greedy ears.
TriangulationChoice best_triangulation(int n, const std::function<double(int, int, int)>& score,
                                       int max_valence = 12);

// One level of vertex removal (see above); locked: per vertex, the level that
// locked it (the caller keeps it across levels).
LevelStats run_removal_level(CollapseMesh& mesh, SurfaceMap& map, const HierarchyOptions& options, double diag,
                             int level, std::vector<int32_t>& locked, const Progress& progress);

}  // namespace ecmaps
