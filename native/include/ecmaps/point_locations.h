// point_locations: where every original vertex is on the working mesh: the
// map of §2.3 itself, as the collapses carry it. An original vertex is either
// still a working vertex (face -1; vertex_of names it) or a point (a working
// face and barycentrics in that face's corner order). Each working face lists
// the points in it, so that a change of a face relocates exactly its points.
// surface_map.h changes it; a change that is refused leaves it as it was.
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

struct PointLocations {
  PointLocations(int64_t num_vertices, int64_t num_faces)
      : at(num_vertices), origin(num_vertices), in_face(num_faces) {
    for (int64_t v = 0; v < num_vertices; ++v) at[v].vertex_of = origin[v] = int32_t(v);
  }

  // One original vertex's place, kept together: the orientation check of a
  // collapse reads all three fields of tens of scattered points.
  struct Location {
    int32_t face = -1;                              // the working face it is in, or -1
    int32_t vertex_of = -1;                         // the working vertex it is (face -1), else -1
    Eigen::Vector3d bary = Eigen::Vector3d::Zero();  // barycentrics in face (its corner order)
  };
  std::vector<Location> at;             // original vertex -> its place
  std::vector<int32_t> origin;          // working vertex -> the original vertex it still is, or -1
  std::vector<std::vector<int32_t>> in_face;  // working face -> the points in it
};

}  // namespace ecmaps
