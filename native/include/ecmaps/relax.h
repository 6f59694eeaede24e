// relax: better-shaped base triangles by moving base vertices within their
// z^a charts, the map carried along (going past the paper, whose §2.2 shape
// term only chooses among collapses). Each interior base vertex moves to the
// centroid of its ring in its own z^a chart, and in space to where that
// point lies on its fan, when that raises the smallest angle of its faces;
// every original vertex in those faces is located again in that chart
// (SurfaceMap::try_relocate), under the same checks as a collapse. A few
// passes in vertex order (each move sees the earlier ones); feature,
// boundary and tip vertices (a cone deficit over 1 radian) stay; saddles
// (an angle excess, however large) move.
#pragma once

#include "ecmaps/surface_map.h"

namespace ecmaps {

struct RelaxStats {
  int64_t moves = 0;     // relocations done
  int64_t refused = 0;   // improving relocations the map's checks refused
  double seconds = 0.0;
};

// min_gain_degrees: the least rise of a fan's smallest angle that is worth a move.
RelaxStats relax_base(CollapseMesh& mesh, SurfaceMap& map, double min_normal_cos, int passes,
                      double min_gain_degrees, const Progress& progress = {});

}  // namespace ecmaps
