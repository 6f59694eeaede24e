// relax: better-shaped base triangles by moving base vertices within their
// z^a charts, the map carried along (going past the paper, whose §2.2 shape
// term only chooses among collapses). Each interior base vertex moves to the
// centroid of its ring in its own z^a chart, and in space to where that
// point lies on its fan, when that raises the smallest angle of its faces;
// every original vertex in those faces is located again in that chart
// (SurfaceMap::try_relocate), under the same checks as a collapse. A few
// passes in vertex order (each move sees the earlier ones); feature,
// boundary and tip vertices (a cone deficit over 1 radian) stay; saddles
// (an angle excess, however large) move. After each pass of moves, every
// inner edge that is no constraint edge is flipped where the two faces on
// the other diagonal are better shaped (SurfaceMap::try_flip: the quad laid
// out flat, its points located again there, under the same checks): the
// caps that moves cannot mend, where a vertex's ring has a gap of 120-165
// degrees between two neighbours.
#pragma once

#include "ecmaps/surface_map.h"

namespace ecmaps {

struct RelaxStats {
  int64_t moves = 0;     // relocations done
  int64_t refused = 0;   // improving relocations the map's checks refused
  int64_t flips = 0;     // edge flips done
  int64_t flips_refused = 0;  // improving flips refused (the map's checks, or the other diagonal an edge already)
  double seconds = 0.0;
};

// min_gain_degrees: the least rise of a fan's smallest angle that is worth a move.
RelaxStats relax_base(CollapseMesh& mesh, SurfaceMap& map, double min_normal_cos, int passes,
                      double min_gain_degrees, const Progress& progress = {});

}  // namespace ecmaps
