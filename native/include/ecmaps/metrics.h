// metrics: what the statistics report about a mesh (paper §4): its topology
// (components, boundary loops, Euler characteristic, genus), the shape of
// its triangles (smallest angle, radius ratio), and how much a map distorts
// (per original triangle, the affine map onto its image, singular values
// s1 >= s2):
//   conformal distortion s1 / s2 (1: angles kept), area-weighted mean and max
//   area distortion s1 s2 against the total area ratio (1: areas kept), as
//       max(x, 1/x), area-weighted mean and max
//   L2 stretch of Sander et al. 2001 of the inverse map (base -> surface),
//       normalised by the total areas so that 1 is the optimum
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

struct Distortion {
  double conformal_mean = 0, conformal_max = 0;
  double area_mean = 0, area_max = 0;
  double l2_stretch = 0;
  int64_t degenerate = 0;  // triangles whose image (or itself) has no area: left out
  int64_t chord_images = 0;  // images spanning base faces that no hinge unfolds: their chord triangle
};
// image[f]: the image of original face f as three points (any plane in space).
Distortion distortion(const MeshView& original, const std::vector<std::array<Vec3, 3>>& image);

// The images of the original faces on the base: corners at their base points,
// a corner in another base face unfolded into the first corner's face's plane
// across their shared edge (the hinge map); where the faces share no edge,
// the chord triangle through the points in space (counted by distortion()).
std::vector<std::array<Vec3, 3>> base_images(const MeshView& original, const MeshView& base,
                                             const int32_t* vertex_face, const double* vertex_bary,
                                             int64_t& chord_images);

}  // namespace ecmaps
