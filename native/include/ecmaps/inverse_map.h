// inverse_map: from the base domain back to the original surface (paper §3).
// Given the forward map (each original vertex -> base face + barycentric),
// every parameter point (base face, barycentric) gets its point on the
// original surface:
//
//   for each base vertex u: the z^a map of its 1-ring (base_charts.h; it closes
//       exactly, so it has no seam), and the images of the original triangles whose corners
//       all lie in the ring's faces, bucketed in a uniform grid
//   to_surface(f, w): an image lying flat in f that holds w, if any; else in
//       the chart of f's corner with the largest weight (ties: the smaller
//       vertex id), the image containing w (grid lookup; where images
//       overlap, the one that holds the point best in space); else, in a gap
//       of that chart, the image in space nearest over the corners' charts;
//       then the original triangle's corners interpolated with the
//       barycentrics there
//
// A point on a shared base edge picks the same vertex, hence the same chart,
// from both faces; a point on a base vertex (SurfacePoint::on_vertex) is that vertex's back-mapped
// position (backmap, the same chart's origin).
#pragma once

#include <memory>

#include "ecmaps/forward_map.h"

namespace ecmaps {

class BaseCharts;  // base_charts.h

struct BackmapStats;  // backmap.h

class InverseMap {
 public:
  // Building polls progress (a cancel throws CancelledError).
  explicit InverseMap(const ForwardMap& map, const Progress& progress = {});
  ~InverseMap();
  InverseMap(InverseMap&&) noexcept;

  // The original face and barycentrics of parameter point (base face, w).
  // w need not be normalised exactly; it is clamped to the face. Thread-safe.
  SurfacePoint locate(int32_t base_face, const Eigen::Vector3d& w) const;
  Vec3 to_surface(int32_t base_face, const Eigen::Vector3d& w) const;

  // Base vertex j on the original surface (exact location, see backmap.h).
  const SurfacePoint& base_vertex_point(int32_t j) const;
  // The base face each original face belongs to, by its centroid.
  std::vector<int32_t> patch_of_face() const;

  // How the base vertices were located (see backmap.h).
  const BackmapStats& backmap_stats() const;
  const BaseCharts& base_charts() const;  // the charts it reads points in (the edge classification's too)
  int64_t fallbacks() const;  // lookups that found no image and took the nearest
  int64_t images() const;     // triangle images stored over all base faces

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ecmaps
