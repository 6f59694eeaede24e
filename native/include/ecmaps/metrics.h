// metrics: what the statistics report about a mesh (paper §4): its topology
// (components, boundary loops, Euler characteristic, genus) and the shape of
// its triangles (smallest angle, radius ratio). Used on the input and the base.
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

struct Topology {
  int64_t vertices = 0, edges = 0, faces = 0;  // referenced vertices only
  int64_t components = 0, boundary_loops = 0;
  int64_t euler = 0;
  int64_t genus = 0;  // total over components: (2 c - chi - b) / 2
};
Topology topology(const MeshView& mesh, const Progress& progress = {});

struct TriangleQuality {
  double min_angle_mean = 0, min_angle_min = 0, min_angle_p01 = 0;  // degrees
  double radius_ratio_mean = 0;                                     // 2 r_in / r_out, 1 for an equilateral triangle
};
TriangleQuality triangle_quality(const MeshView& mesh);

}  // namespace ecmaps
