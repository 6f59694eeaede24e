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
  edges.reserve(size_t(3 * m.num_faces));
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("validate");
    for (int k = 0; k < 3; ++k) {
      int32_t u = m.faces[3 * f + k], v = m.faces[3 * f + (k + 1) % 3];
      used[u] = 1;
      parent[find(u)] = find(v);
      edges.push_back({std::min(u, v), std::max(u, v)});
    }
  }
  sort_by_vertex(edges, m.num_vertices, [](const std::pair<int32_t, int32_t>& e) { return e.first; }, progress,
                 "validate");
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

namespace {

// Singular values of the 2x2 Jacobian from triangle P (in its own plane) to
// triangle Q (in its own plane), and the two areas.
bool singular_values(const std::array<Vec3, 3>& P, const std::array<Vec3, 3>& Q, double& s1, double& s2,
                     double& area_p, double& area_q) {
  auto frame = [](const std::array<Vec3, 3>& T, Eigen::Matrix2d& E, double& area) {
    const Vec3 e1 = T[1] - T[0], e2 = T[2] - T[0];
    const Vec3 n = e1.cross(e2);
    area = 0.5 * n.norm();
    const double l1 = e1.norm();
    if (!(area > 0) || !(l1 > 0)) return false;
    const Vec3 x = e1 / l1, y = n.cross(e1).normalized();
    E << l1, e2.dot(x), 0.0, e2.dot(y);
    return true;
  };
  Eigen::Matrix2d A, B;
  if (!frame(P, A, area_p) || !frame(Q, B, area_q)) return false;
  const Eigen::Matrix2d J = B * A.inverse();
  // Closed form for 2x2: s1,2 = sqrt((|J|_F^2 +- sqrt(|J|_F^4 - 4 det^2)) / 2).
  const double f = J.squaredNorm(), d = std::abs(J.determinant());
  const double root = std::sqrt(std::max(f * f - 4 * d * d, 0.0));
  s1 = std::sqrt(0.5 * (f + root));
  s2 = std::sqrt(std::max(0.5 * (f - root), 0.0));
  if (s2 < s1 * 1e-12) s2 = d / s1;  // cancellation: det = s1 s2 is exact
  return s2 > 0;
}

}  // namespace

Distortion distortion(const MeshView& m, const std::vector<std::array<Vec3, 3>>& image) {
  Distortion out;
  struct Item {
    double s1, s2, area_p, area_q;
  };
  std::vector<Item> items;
  double total_p = 0, total_q = 0;
  for (int64_t f = 0; f < m.num_faces; ++f) {
    const Face t = m.face(f);
    const std::array<Vec3, 3> P = {m.vertex(t[0]), m.vertex(t[1]), m.vertex(t[2])};
    Item it;
    if (!singular_values(P, image[f], it.s1, it.s2, it.area_p, it.area_q)) {
      ++out.degenerate;
      continue;
    }
    items.push_back(it);
    total_p += it.area_p, total_q += it.area_q;
  }
  if (items.empty() || !(total_p > 0) || !(total_q > 0)) return out;
  const double scale = total_q / total_p;  // the area ratio a map without area distortion has
  double stretch = 0;
  for (const Item& it : items) {
    const double w = it.area_p / total_p;
    const double conformal = it.s1 / it.s2;
    const double a = it.s1 * it.s2 / scale, area = std::max(a, 1.0 / a);
    out.conformal_mean += w * conformal, out.conformal_max = std::max(out.conformal_max, conformal);
    out.area_mean += w * area, out.area_max = std::max(out.area_max, area);
    // Sander et al.: the inverse map's singular values are 1/s2 >= 1/s1;
    // L2(T)^2 = (1/s1^2 + 1/s2^2) / 2, averaged over the surface area.
    stretch += w * 0.5 * (1.0 / (it.s1 * it.s1) + 1.0 / (it.s2 * it.s2));
  }
  out.l2_stretch = std::sqrt(stretch) * std::sqrt(scale);
  return out;
}

std::vector<std::array<Vec3, 3>> base_images(const MeshView& original, const MeshView& base,
                                             const int32_t* vertex_face, const double* vertex_bary,
                                             int64_t& chord_images) {
  chord_images = 0;
  auto corner = [&](int32_t g, int k) { return base.vertex(base.faces[3 * g + k]); };
  auto point = [&](int32_t v, const std::array<Vec3, 3>& c) {
    const double* w = vertex_bary + 3 * v;
    return Vec3(w[0] * c[0] + w[1] * c[1] + w[2] * c[2]);
  };
  std::vector<std::array<Vec3, 3>> out(original.num_faces);
  for (int64_t f = 0; f < original.num_faces; ++f) {
    const Face t = original.face(f);
    const int32_t g0 = vertex_face[t[0]];
    bool chord = false;
    for (int k = 0; k < 3; ++k) {
      const int32_t v = t[k], g = vertex_face[v];
      std::array<Vec3, 3> c = {corner(g, 0), corner(g, 1), corner(g, 2)};
      if (g != g0 && g >= 0 && g0 >= 0) {
        // The edge g shares with g0, and g's far corner turned about it into g0's plane.
        int shared[2], n = 0, far = -1;
        for (int a = 0; a < 3; ++a) {
          bool in = false;
          for (int b = 0; b < 3; ++b) in |= base.faces[3 * g + a] == base.faces[3 * g0 + b];
          if (in && n < 2) shared[n++] = a;
          else far = a;
        }
        if (n == 2 && far >= 0) {
          const Vec3 u = c[shared[0]], w = c[shared[1]];
          const Vec3 e = (w - u).normalized();
          const Vec3 n0 = (corner(g0, 1) - corner(g0, 0)).cross(corner(g0, 2) - corner(g0, 0)).normalized();
          Vec3 out_dir = e.cross(n0);  // in g0's plane, across the edge
          Vec3 third = Vec3::Zero();
          for (int b = 0; b < 3; ++b) third += corner(g0, b) / 3.0;
          if (out_dir.dot(third - u) > 0) out_dir = -out_dir;
          const Vec3 q = c[far] - u;
          const double along = q.dot(e), height = (q - along * e).norm();
          c[far] = u + along * e + height * out_dir;
        } else {
          chord = true;  // the chord triangle in space: corners at their own points
        }
      }
      out[f][k] = g >= 0 ? point(v, c) : original.vertex(v);
    }
    chord_images += chord;
  }
  return out;
}

}  // namespace ecmaps
