// base_charts: the base's adjacency and per-vertex z^a charts, one builder for
// the inverse map and the edge classification (paper §3). See base_charts.h.
#include "ecmaps/base_charts.h"

#include <algorithm>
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
    c.centre = u;
    c.mesh = &mesh_;
    if (c.flattened) unfold_outer_faces(u, c);
  }
}

void BaseCharts::unfold_outer_faces(int32_t centre, BaseChart& c) const {
  const Ring& ring = c.ring;
  const std::vector<Vec2>& z = c.z;
  const int n = int(ring.verts.size());
  for (int i = 0; i + (ring.closed ? 0 : 1) < n; ++i) {
    const int32_t a = ring.verts[i], b = ring.verts[(i + 1) % n];
    int32_t shared[2];
    if (mesh_.shared_faces(a, b, shared) != 2) continue;
    const int32_t g = shared[0] == ring.faces[i] ? shared[1] : shared[0];
    const Face& t = mesh_.face(g);
    const int apex = corner_of(t, a) >= 0 && corner_of(t, b) >= 0 ? 3 - corner_of(t, a) - corner_of(t, b) : -1;
    if (apex < 0 || t[apex] == centre) continue;
    const Vec2 &za = z[i], &zb = z[(i + 1) % n];
    Vec2 zx;
    const bool unfolded = ring.index_of(t[apex]) < 0;
    if (!unfolded) {
      zx = z[ring.index_of(t[apex])];
    } else {
      const Vec3 e = mesh_.position(b) - mesh_.position(a), x = mesh_.position(t[apex]) - mesh_.position(a);
      const double len2 = e.squaredNorm();
      if (!(len2 > 0)) continue;
      const double along = x.dot(e) / len2, height = (x - along * e).norm() / std::sqrt(len2);
      const Vec2 d = zb - za;
      zx = za + along * d + height * Vec2(d.y(), -d.x());  // right of a -> b: away from the centre
    }
    std::array<Vec2, 3> corners;
    corners[corner_of(t, a)] = za, corners[corner_of(t, b)] = zb, corners[apex] = zx;
    c.outer_faces.push_back(g);
    c.outer_z.push_back(corners);
    c.outer_unfolded.push_back(unfolded);
  }
}

bool BaseChart::position(int32_t f, const double* w, Vec2& out, bool* outer) const {
  out = Vec2::Zero();
  if (std::find(ring.faces.begin(), ring.faces.end(), f) != ring.faces.end()) {
    out = point(mesh->face(f), centre, w);
    return true;
  }
  const auto jt = std::find(outer_faces.begin(), outer_faces.end(), f);
  if (jt == outer_faces.end()) return false;
  if (outer) *outer = true;
  const auto& c = outer_z[size_t(jt - outer_faces.begin())];
  for (int k = 0; k < 3; ++k) out += w[k] * c[k];
  return true;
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
