// metrics: topology and triangle quality of a mesh (paper §4). See metrics.h.
#include "ecmaps/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ecmaps {

Topology topology(const MeshView& m, const Progress& progress) {
  Topology t;
  t.faces = m.num_faces;
  std::vector<int32_t> parent(m.num_vertices);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> used(m.num_vertices, 0);
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("validate");
    for (int k = 0; k < 3; ++k) {
      int32_t u = m.faces[3 * f + k], v = m.faces[3 * f + (k + 1) % 3];
      used[u] = 1;
      parent[find(u)] = find(v);
      edges.push_back({std::min(u, v), std::max(u, v)});
    }
  }
  sort_polled(edges, progress, "validate");
  // Boundary edges are the ones seen once; they join into loops at vertices.
  std::vector<int32_t> bparent(m.num_vertices);
  std::iota(bparent.begin(), bparent.end(), 0);
  auto bfind = [&](int32_t x) {
    while (bparent[x] != x) x = bparent[x] = bparent[bparent[x]];
    return x;
  };
  std::vector<char> on_boundary(m.num_vertices, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    ++t.edges;
    if (j - i == 1) {
      on_boundary[edges[i].first] = on_boundary[edges[i].second] = 1;
      bparent[bfind(edges[i].first)] = bfind(edges[i].second);
    }
    i = j;
  }
  for (int32_t v = 0; v < m.num_vertices; ++v) {
    if (!used[v]) continue;
    ++t.vertices;
    t.components += find(v) == v;
    t.boundary_loops += on_boundary[v] && bfind(v) == v;
  }
  t.euler = t.vertices - t.edges + t.faces;
  t.genus = (2 * t.components - t.euler - t.boundary_loops) / 2;
  return t;
}

TriangleQuality triangle_quality(const MeshView& m) {
  TriangleQuality q;
  if (m.num_faces == 0) return q;
  std::vector<double> min_angles(m.num_faces);
  double ratio_sum = 0;
  for (int64_t f = 0; f < m.num_faces; ++f) {
    Face t = m.face(f);
    Vec3 p[3] = {m.vertex(t[0]), m.vertex(t[1]), m.vertex(t[2])};
    double l[3], smallest = 180;
    for (int k = 0; k < 3; ++k) {
      Vec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
      l[k] = (p[(k + 1) % 3] - p[(k + 2) % 3]).norm();
      smallest = std::min(smallest, std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / M_PI);
    }
    min_angles[f] = smallest;
    double s = 0.5 * (l[0] + l[1] + l[2]);
    double area = std::sqrt(std::max(0.0, s * (s - l[0]) * (s - l[1]) * (s - l[2])));
    // r_in = A / s, r_out = l0 l1 l2 / (4 A): 2 r_in / r_out = 8 A^2 / (s l0 l1 l2)
    double denom = s * l[0] * l[1] * l[2];
    ratio_sum += denom > 0 ? 8 * area * area / denom : 0;
  }
  q.radius_ratio_mean = ratio_sum / double(m.num_faces);
  q.min_angle_mean = std::accumulate(min_angles.begin(), min_angles.end(), 0.0) / double(m.num_faces);
  std::sort(min_angles.begin(), min_angles.end());
  q.min_angle_min = min_angles.front();
  q.min_angle_p01 = min_angles[size_t(0.01 * double(m.num_faces - 1))];
  return q;
}

}  // namespace ecmaps
