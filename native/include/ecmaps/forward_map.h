// forward_map: the map as parameterize() leaves it, read by the inverse side
// (paper §3: the inverse map, the edge classification, the back-map, and the
// remesh after them, §4). Each original vertex is a point of the base domain,
// a base face and barycentrics there; each point the inverse map answers is a
// point of the original surface, an original face and barycentrics. Both are
// a SurfacePoint, read against the mesh it belongs to.
//
// One tolerance, kBaryTolerance, decides everywhere whether a point sits on a
// corner or an edge of its face, so the inverse map, the edge classification,
// the back-map's area test and the fold check agree on where a point is.
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

// A barycentric weight at or below kBaryTolerance is none; one at or above
// 1 - kBaryTolerance puts the point on that corner. Why 1e-12: it is the
// tolerance the inverse map (a parameter point on a base vertex) and the fold
// check (a corner's support) already used, so they keep their results; the
// edge classification and the area test used to ask for exactly 1.0, and the
// forward map writes exactly 1.0 for a vertex on a base vertex (a kept
// original vertex, or a point at a chart's origin, whose barycentrics come
// out exact), while its other weights lie far from 1: on the shared meshes
// none lies within 1e-9 of a corner without being on it. A weight within
// 1e-12 of 1 is a point within 1e-12 of an edge's length from the corner,
// below the round-off of the positions, so calling it on the corner changes
// where nothing is, and makes all readers agree where it is.
constexpr double kBaryTolerance = 1e-12;

// A point on a triangle mesh: a face and barycentrics there (the base domain
// for an original vertex's image, the original surface for a located point).
struct SurfacePoint {
  int32_t face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();

  // In space, on the mesh whose face it names.
  Vec3 position(const MeshView& mesh) const {
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < 3; ++k) p += bary[k] * mesh.vertex(mesh.faces[3 * int64_t(face) + k]);
    return p;
  }
  // The corner it sits on (0..2), or -1.
  int on_vertex() const {
    for (int k = 0; k < 3; ++k)
      if (bary[k] >= 1.0 - kBaryTolerance) return k;
    return -1;
  }
  // Off the corners, on an edge: the corner opposite that edge (the edge is
  // (k+1, k+2)), or -1.
  int on_edge() const {
    if (on_vertex() >= 0) return -1;
    for (int k = 0; k < 3; ++k)
      if (bary[k] <= kBaryTolerance) return k;
    return -1;
  }
  // Whether corner k carries weight (the point lies in every face around the
  // corners that do).
  bool weighs(int k) const { return bary[k] > kBaryTolerance; }
};

// The forward map, borrowed from the caller's arrays (a Parameterization, or
// numpy arrays through the bindings).
struct ForwardMap {
  MeshView original;                  // #V by 3, #F by 3
  MeshView base;                      // #Vb by 3, #Fb by 3
  const int32_t* vertex_face;         // #V: base face of each original vertex (-1: unused)
  const double* vertex_bary;          // #V by 3
  const int32_t* base_vertex_origin;  // #Vb: the original vertex a base vertex is, or -1

  // Original vertex i's point on the base (face -1 for an unused vertex).
  SurfacePoint image(int64_t i) const {
    return {vertex_face[i], Eigen::Vector3d(vertex_bary[3 * i], vertex_bary[3 * i + 1], vertex_bary[3 * i + 2])};
  }
};

// Each original vertex's point on the base, in space (NaN for unused vertices).
std::vector<Vec3> base_points_of_vertices(const ForwardMap& map);

}  // namespace ecmaps
