// backmap: base vertices on the original surface (paper §3). See backmap.h.
#include "ecmaps/backmap.h"

#include <algorithm>
#include <cmath>

#include "ecmaps/flatten.h"
#include "ecmaps/mesh.h"

namespace ecmaps {

std::vector<SurfacePoint> backmap(const ForwardMap& m, BackmapStats& stats) {
  const int64_t nb = m.base.num_vertices, n = m.original.num_vertices;
  std::vector<SurfacePoint> out(nb);
  // Original vertex -> its original faces, and base face -> its original vertices.
  std::vector<std::vector<int32_t>> faces_of(n), points_in(m.base.num_faces);
  for (int64_t f = 0; f < m.original.num_faces; ++f)
    for (int k = 0; k < 3; ++k) faces_of[m.original.faces[3 * f + k]].push_back(int32_t(f));
  for (int64_t i = 0; i < n; ++i)
    if (m.vertex_face[i] >= 0) points_in[m.vertex_face[i]].push_back(int32_t(i));

  CollapseMesh base(m.base);
  std::vector<int32_t> seen(m.original.num_faces, -1);
  for (int32_t j = 0; j < nb; ++j) {
    const int32_t o = m.base_vertex_origin[j];
    if (o >= 0) {  // an original vertex: exactly itself
      ++stats.original_vertices;
      const int32_t f = faces_of[o].front();
      out[j].face = f;
      for (int k = 0; k < 3; ++k) out[j].bary[k] = m.original.faces[3 * f + k] == o ? 1.0 : 0.0;
      continue;
    }
    Ring ring;
    std::vector<Vec2> z;
    std::vector<Vec3> ring_pos;
    if (!base.ring(j, ring)) continue;
    for (int32_t r : ring.verts) ring_pos.push_back(base.position(r));
    if (!za_flatten(base.position(j), ring_pos, ring.closed, {-1, -1}, z)) continue;
    // Chart position of a point given in one of the ring's faces.
    auto chart = [&](int32_t f, const double* w, Vec2& p) {
      auto it = std::find(ring.faces.begin(), ring.faces.end(), f);
      if (it == ring.faces.end()) return false;
      p = Vec2::Zero();
      for (int k = 0; k < 3; ++k) {
        const int32_t v = m.base.faces[3 * f + k];
        if (v != j) p += w[k] * z[ring.index_of(v)];
      }
      return true;
    };
    double best = -INFINITY;
    for (int32_t g : ring.faces)
      for (int32_t q : points_in[g])
        for (int32_t t : faces_of[q]) {
          if (seen[t] == j) continue;
          seen[t] = j;
          Vec2 c[3];
          bool placed = true;
          for (int k = 0; k < 3 && placed; ++k) {
            const int32_t v = m.original.faces[3 * t + k];
            placed = chart(m.vertex_face[v], m.vertex_bary + 3 * v, c[k]);
          }
          Eigen::Vector3d w;
          if (!placed || !barycentric(Vec2::Zero(), c[0], c[1], c[2], w)) continue;
          if (w.minCoeff() > best) {
            best = w.minCoeff();
            out[j].face = t;
            out[j].bary = w;
          }
        }
    if (out[j].face < 0) continue;
    (best >= -1e-9 ? stats.located : stats.nearest)++;
    out[j].bary = out[j].bary.cwiseMax(0.0);
    out[j].bary /= out[j].bary.sum();
  }
  return out;
}

}  // namespace ecmaps
