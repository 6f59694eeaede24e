// base_charts: the base's adjacency and per-vertex z^a charts, one builder for
// the inverse map and the edge classification (paper §3). See base_charts.h.
#include "ecmaps/base_charts.h"

#include <cmath>

#include "ecmaps/flatten.h"

namespace ecmaps {

BaseCharts::BaseCharts(const MeshView& base, const Progress& progress, const char* stage)
    : view_(base), mesh_(base), charts_(size_t(base.num_vertices)) {
  std::vector<Vec3> ring_pos;
  for (int32_t u = 0; u < base.num_vertices; ++u) {
    progress.tick(stage);
    BaseChart& c = charts_[size_t(u)];
    // A vertex whose faces are not one fan has no chart; its partial ring is
    // dropped, so that nothing reads a ring without positions.
    if (!mesh_.ring(u, c.ring)) {
      c.ring = Ring();
      continue;
    }
    ring_pos.clear();
    for (int32_t r : c.ring.verts) ring_pos.push_back(mesh_.position(r));
    // Open rings keep their true angles (open_as_is, flatten.h): a chart for
    // looking points up, without the half-disk's degenerate one-face case.
    c.flattened = za_flatten(mesh_.position(u), ring_pos, c.ring.closed, {-1, -1}, c.z, true);
  }
}

int32_t BaseCharts::across(int32_t f, int32_t u, int32_t v) const {
  for (int32_t g : mesh_.vertex_faces(u))
    if (g != f && corner_of(mesh_.face(g), v) >= 0) return g;
  return -1;
}

int BaseCharts::shared(int32_t f, int32_t g, int32_t out[3]) const {
  int n = 0;
  for (int32_t v : mesh_.face(f))
    if (corner_of(mesh_.face(g), v) >= 0) out[n++] = v;
  return n;
}

double BaseCharts::angle(int32_t f, int32_t v) const {
  const Face& t = mesh_.face(f);
  const int c = corner_of(t, v);
  const Vec3 a = mesh_.position(t[(c + 1) % 3]) - mesh_.position(v), b = mesh_.position(t[(c + 2) % 3]) - mesh_.position(v);
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace ecmaps
