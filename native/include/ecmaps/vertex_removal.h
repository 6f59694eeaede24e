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
// The removal scheme itself (scheme="vertex_removal" in parameterize) is not
// built yet; these are its first part.
#pragma once

#include <functional>

#include "ecmaps/common.h"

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

}  // namespace ecmaps
