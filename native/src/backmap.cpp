// backmap: base vertices on the original surface (paper §3). See backmap.h.
#include "ecmaps/backmap.h"

#include <algorithm>
#include <cmath>

namespace ecmaps {

std::vector<SurfacePoint> backmap(const InverseMap& inverse, BackmapStats& stats) {
  stats = BackmapStats();
  const int64_t nb = inverse.forward_map().base.num_vertices;
  std::vector<SurfacePoint> out(nb);
  for (int32_t j = 0; j < nb; ++j) {
    out[j] = inverse.base_vertex_point(j);
    switch (inverse.base_vertex_location(j)) {
      case BaseVertexLocation::Original: ++stats.original_vertices; break;
      case BaseVertexLocation::InChart: ++stats.located; break;
      case BaseVertexLocation::NearestInChart: ++stats.nearest; break;
      case BaseVertexLocation::Anywhere: ++stats.anywhere; break;
    }
  }
  return out;
}

AreaTestStats area_test_backmap(const ForwardMap& m, const EdgeClassification& ec,
                                const std::vector<SurfacePoint>& exact) {
  AreaTestStats st;
  // Cross points of each original edge, and the faces each edge's sequence passes.
  std::vector<std::vector<size_t>> crossings(ec.edges.size());
  for (size_t c = 0; c < ec.cross_points.size(); ++c) crossings[ec.cross_points[c].edge].push_back(c);
  auto edge_index = [&](int32_t a, int32_t b) {
    const std::array<int32_t, 2> key = {std::min(a, b), std::max(a, b)};
    return size_t(std::lower_bound(ec.edges.begin(), ec.edges.end(), key) - ec.edges.begin());
  };
  std::vector<int32_t> claimed_face(m.base.num_vertices, -1);
  // An original vertex mapped onto a new base vertex (on_vertex, the
  // inverse map's own test): the area test cannot see it (every set is cut
  // at it), but it is that vertex's place.
  for (int64_t f = 0; f < m.original.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t v = m.original.faces[3 * f + k];
      const SurfacePoint image = m.image(v);
      const int c = image.face >= 0 ? image.on_vertex() : -1;
      if (c < 0) continue;
      const int32_t b = m.base.faces[3 * image.face + c];
      if (m.base_vertex_origin[b] < 0 && claimed_face[b] < 0) {
        claimed_face[b] = int32_t(f);
        ++st.claims;
      }
    }
  for (int64_t f = 0; f < m.original.num_faces; ++f) {
    const int32_t* t = m.original.faces + 3 * f;
    // F's boundary in F's barycentric coordinates: corners and cross points,
    // each with the base faces whose closure holds it.
    struct Item {
      Vec2 q;
      int32_t corner = -1;               // original vertex, or -1 for a cross point
      int32_t base_u = -1, base_v = -1;  // the base edge of a cross point
    };
    std::vector<Item> walk;
    std::vector<int32_t> faces;
    const Vec2 corner[3] = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[k], b = t[(k + 1) % 3];
      const size_t e = edge_index(a, b);
      walk.push_back({corner[k], a});
      std::vector<std::pair<double, size_t>> along;
      for (size_t c : crossings[e]) along.push_back({a < b ? ec.cross_points[c].t : 1.0 - ec.cross_points[c].t, c});
      std::sort(along.begin(), along.end());
      for (const auto& [s_along, c] : along)
        walk.push_back({corner[k] + s_along * (corner[(k + 1) % 3] - corner[k]), -1, ec.cross_points[c].base_u,
                        ec.cross_points[c].base_v});
      for (int64_t i = ec.sequence_start[e]; i < ec.sequence_start[e + 1]; ++i) faces.push_back(ec.sequence_faces[i]);
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    if (faces.size() < 3) continue;
    auto in_closure = [&](const Item& it, int32_t g) {
      const int32_t* gv = m.base.faces + 3 * g;
      auto has = [&](int32_t v) { return gv[0] == v || gv[1] == v || gv[2] == v; };
      if (it.corner < 0) return has(it.base_u) && has(it.base_v);
      const SurfacePoint image = m.image(it.corner);
      for (int c = 0; c < 3; ++c)  // every base vertex carrying weight must be g's
        if (image.weighs(c) && !has(m.base.faces[3 * image.face + c])) return false;
      return true;
    };
    // The intersection set of each base face crossed: the boundary points in
    // it, in boundary order; their areas sum to Area(F) unless a base vertex
    // inside F was cut off.
    double total = 0;
    for (int32_t g : faces) {
      std::vector<Vec2> poly;
      for (const Item& it : walk)
        if (in_closure(it, g)) poly.push_back(it.q);
      double area = 0;
      for (size_t i = 0; i < poly.size(); ++i) {
        const Vec2 &p = poly[i], &q = poly[(i + 1) % poly.size()];
        area += p.x() * q.y() - p.y() * q.x();
      }
      total += 0.5 * area;
    }
    if (!(total < 0.5 * (1 - 1e-9))) continue;  // the sets fill F: no base vertex inside
    // The common vertex of the faces crossed, placed at the cross points' barycenter.
    int32_t common = -1;
    for (int k = 0; k < 3 && common < 0; ++k) {
      const int32_t v = m.base.faces[3 * faces[0] + k];
      bool in_all = true;
      for (int32_t g : faces) {
        bool has = false;
        for (int c = 0; c < 3; ++c) has |= m.base.faces[3 * g + c] == v;
        in_all &= has;
      }
      if (in_all) common = v;
    }
    if (common < 0 || m.base_vertex_origin[common] >= 0 || claimed_face[common] >= 0) continue;
    ++st.claims;
    claimed_face[common] = int32_t(f);
  }
  st.face = claimed_face;
  for (int64_t j = 0; j < m.base.num_vertices; ++j) {
    if (m.base_vertex_origin[j] >= 0) continue;
    ++st.new_vertices;
    if (claimed_face[j] < 0) continue;
    ++st.found;
    // The same place: the exact point lies in the claimed face's closure (a
    // point on an original edge or vertex lies in every face around it).
    const int32_t* claimed = m.original.faces + 3 * claimed_face[j];
    bool same = true;
    for (int k = 0; k < 3; ++k) {
      const int32_t v = m.original.faces[3 * exact[j].face + k];
      if (exact[j].weighs(k)) same &= claimed[0] == v || claimed[1] == v || claimed[2] == v;
    }
    (same ? st.agree : st.disagree)++;
  }
  return st;
}

}  // namespace ecmaps
