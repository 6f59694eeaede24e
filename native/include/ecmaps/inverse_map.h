// inverse_map: from the base domain back to the original surface (paper §3).
// Given the forward map (each original vertex -> base face + barycentric),
// every parameter point (base face, barycentric) gets its point on the
// original surface:
//
//   the exact answer first: the overlay (overlay.h) cuts every original
//       triangle along its edges' cross points (the edge classification's,
//       built here) into a fan of pieces in one base vertex's z^a chart; the
//       piece holding the point (in the grids of the charts of the face's
//       corners, then of the charts the face lies just outside the ring of)
//       answers, linearly; a triangle whose corners all lie in one base face
//       is a flat image there, answered first
//   where no piece holds the point, or pieces that hold it put it at two
//       places (beside a triangle the overlay could not lay out), the charts:
//   for each base vertex u: the z^a map of its 1-ring (base_charts.h; it closes
//       exactly, so it has no seam), and the images of the original triangles whose corners
//       all lie in the ring's faces, bucketed in a uniform grid
//   to_surface(f, w): in the chart of f's corner with the largest weight
//       (ties: the smaller vertex id), the image containing w (grid lookup;
//       where images overlap, the one that holds the point best in space);
//       else, in a gap of that chart, the image in space nearest over the
//       corners' charts; then the original triangle's corners interpolated
//       with the barycentrics there
//
// A point on a shared base edge picks the same vertex, hence the same chart,
// from both faces; a point on a base vertex (SurfacePoint::on_vertex) is that
// vertex's point on the original surface, found at construction:
//
//   a base vertex that is an original vertex: itself, exactly
//   a new vertex V*: where the overlay puts it (the triangle whose polygon
//       winds around it), else the image holding its own chart's origin (the
//       ring's images before the outer ones), else the image nearest to the
//       origin in that chart, else the nearest image in space anywhere
//
// The charts and the base adjacency are base_charts.h's, which the edge
// classification reads too. The back-map (backmap.h) reads the base vertices'
// points from here.
#pragma once

#include <memory>

#include "ecmaps/forward_map.h"

namespace ecmaps {

class BaseCharts;           // base_charts.h
struct EdgeClassification;  // edge_classification.h
struct Overlay;             // overlay.h

// How a base vertex was put on the original surface (see above).
enum class BaseVertexLocation : uint8_t {
  Original,        // it is an original vertex
  InChart,         // a new vertex, inside an image of its chart
  NearestInChart,  // ... outside them all: the image of its chart nearest to it
  Anywhere,        // ... its chart holds no image: the nearest image in space
};

class InverseMap {
 public:
  // Building polls progress (a cancel throws CancelledError). The edge
  // classification and the overlay are built on `threads` cores (0: every
  // core, threads.h); the result is the same for any number.
  explicit InverseMap(const ForwardMap& map, const Progress& progress = {}, int threads = 0);
  ~InverseMap();
  InverseMap(InverseMap&&) noexcept;

  // The original face and barycentrics of parameter point (base face, w).
  // w need not be normalised exactly; it is clamped to the face. Thread-safe.
  SurfacePoint locate(int32_t base_face, const Eigen::Vector3d& w) const;
  Vec3 to_surface(int32_t base_face, const Eigen::Vector3d& w) const;

  // Base vertex j on the original surface (exact location, above), and how it was found.
  const SurfacePoint& base_vertex_point(int32_t j) const;
  BaseVertexLocation base_vertex_location(int32_t j) const;
  // The base face each original face belongs to, by its centroid.
  std::vector<int32_t> patch_of_face() const;

  const ForwardMap& forward_map() const;  // the map it inverts (its arrays are borrowed)
  const BaseCharts& base_charts() const;  // the charts it reads points in
  const EdgeClassification& classification() const;  // the cross points the overlay is cut along
  const Overlay& overlay() const;
  // The original triangles whose image (a flat image or an overlay piece)
  // holds parameter point (f, w) by at least `margin` in barycentrics: one
  // where the map is bijective, away from the pieces' edges.
  std::vector<int32_t> holders(int32_t f, const Eigen::Vector3d& w, double margin = 1e-9) const;  // the map as pieces, which locate() answers from exactly
  int threads() const;        // as given to the constructor (0: every core)
  int64_t fallbacks() const;  // lookups that found no image and took the nearest
  int64_t outside_pieces() const;  // lookups that no overlay piece held (answered by the charts' images)
  int64_t images() const;     // triangle images over all charts (builds every chart: a diagnostic)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The last resort of point location, when no chart holds an image near P
// (original triangles as large as the base faces): over all original
// triangles, the one whose image in space (base_point: base_points_of_vertices)
// lies nearest to P, at its closest point. Always answers for a non-empty mesh.
SurfacePoint nearest_image(const ForwardMap& map, const std::vector<Vec3>& base_point, const Vec3& P);

}  // namespace ecmaps
