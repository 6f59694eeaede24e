// base_charts: the base domain as the inverse side reads it (paper §3, and the
// edge classification of §2.4 that §3 step 1 builds on): the base mesh's
// adjacency, and for every base vertex u the z^a chart of its 1-ring (flatten.h,
// open rings as they are), in which a point of a face around u is read.
//
// The inverse map places the original triangles' images in these charts, and
// the edge classification decides there on which side of a base vertex an
// original edge passes, so that its cross sequences run where the images lie
// (the area test then finds the original face that exact location does). Both
// read one BaseCharts, built here once, so they cannot drift apart; before,
// each built its own and a comment asked to keep the two in step.
//
// The fold check (fold_check.h) keeps a base adjacency of its own on purpose:
// it must judge the map without the code that built or reads it.
#pragma once

#include "ecmaps/mesh.h"

namespace ecmaps {

// One base vertex's chart: face i of its ring, (u, ring.verts[i], ring.verts[i+1]),
// maps linearly onto (0, z[i], z[i+1]).
struct BaseChart {
  Ring ring;               // u's faces counter-clockwise; empty when they are not one fan
  std::vector<Vec2> z;     // per ring vertex; all zero when the ring is degenerate
  bool flattened = false;  // z is a chart (za_flatten succeeded on a fan)

  // The chart point of barycentrics w in t, a face of the ring around centre.
  Vec2 point(const Face& t, int32_t centre, const double* w) const {
    Vec2 out = Vec2::Zero();
    for (int k = 0; k < 3; ++k)
      if (t[k] != centre) out += w[k] * z[ring.index_of(t[k])];
    return out;
  }
};

class BaseCharts {
 public:
  // Builds every vertex's ring and chart; progress ticks under `stage` (a
  // cancel throws CancelledError).
  explicit BaseCharts(const MeshView& base, const Progress& progress = {}, const char* stage = "base charts");

  const MeshView& view() const { return view_; }
  const CollapseMesh& mesh() const { return mesh_; }
  const Face& face(int32_t f) const { return mesh_.face(f); }
  const Vec3& position(int32_t v) const { return mesh_.position(v); }
  const BaseChart& chart(int32_t u) const { return charts_[size_t(u)]; }

  // The face other than f with both u and v, or -1.
  int32_t across(int32_t f, int32_t u, int32_t v) const;
  // The vertices f and g share, in f's corner order; returns how many.
  int shared(int32_t f, int32_t g, int32_t out[3]) const;
  // The angle of face f at its corner v, in space.
  double angle(int32_t f, int32_t v) const;

 private:
  MeshView view_;
  CollapseMesh mesh_;
  std::vector<BaseChart> charts_;
};

}  // namespace ecmaps
