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

#include <array>

#include "ecmaps/mesh.h"

namespace ecmaps {

// One base vertex's chart: face i of its ring, (u, ring.verts[i], ring.verts[i+1]),
// maps linearly onto (0, z[i], z[i+1]).
struct BaseChart {
  Ring ring;               // u's faces counter-clockwise; empty when they are not one fan
  std::vector<Vec2> z;     // per ring vertex; all zero when the ring is degenerate
  bool flattened = false;  // z is a chart (za_flatten succeeded on a fan)
  // Outside each outer edge (ring i, ring i+1): the base face there and its
  // corners' chart positions (corner order), the apex unfolded by the
  // similarity that takes the edge onto its chart edge. An original triangle
  // larger than the ring's faces then still lies in the chart.
  std::vector<int32_t> outer_faces;
  std::vector<std::array<Vec2, 3>> outer_z;
  // ... whether its apex was unfolded (false: the apex is a ring vertex too,
  // so the face's chart triangle lies over the ring's: no chart of it)
  std::vector<bool> outer_unfolded;

  // The chart point of barycentrics w in t, a face of the ring around centre.
  Vec2 point(const Face& t, int32_t centre, const double* w) const {
    Vec2 out = Vec2::Zero();
    for (int k = 0; k < 3; ++k)
      if (t[k] != centre) out += w[k] * z[ring.index_of(t[k])];
    return out;
  }
  // The chart point of barycentrics w in face f, a face of the ring or one
  // just outside it (*outer is then set), or false for any other face.
  bool position(int32_t f, const double* w, Vec2& out, bool* outer = nullptr) const;
  int32_t centre = -1;
  const CollapseMesh* mesh = nullptr;
};

class BaseCharts {
 public:
  // Builds every vertex's ring and chart; progress ticks under `stage` (a
  // cancel throws CancelledError).
  explicit BaseCharts(const MeshView& base, const Progress& progress = {}, const char* stage = "base charts");
  BaseCharts(const BaseCharts&) = delete;  // each chart points at mesh_
  BaseCharts& operator=(const BaseCharts&) = delete;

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
  void unfold_outer_faces(int32_t centre, BaseChart& c) const;

  MeshView view_;
  CollapseMesh mesh_;
  std::vector<BaseChart> charts_;
};

}  // namespace ecmaps
