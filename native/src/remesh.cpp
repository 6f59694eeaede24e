// remesh: k levels of 1:4 over the base domain, on the original surface (§4).
// See remesh.h.
#include "ecmaps/remesh.h"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

namespace ecmaps {

Remesh remesh(const ForwardMap& m, const InverseMap& inverse, int levels, const int32_t* constraint,
              int64_t num_constraint, bool mend, const Progress& progress, bool limit,
              const std::vector<int32_t>& extra_corners, const OriginalIndex* index, int refine_levels, bool fit,
              bool widen) {
  constexpr const char* kStage = kRemeshStage;
  if (refine_levels < 0 || refine_levels > RemeshOptions::kMaxSmoothLevels || (refine_levels > 0 && !limit))
    throw std::invalid_argument("remesh: refine_levels must be in 0.." + std::to_string(RemeshOptions::kMaxSmoothLevels) +
                                ", and only with limit");
  progress.report(kStage, 0.0);
  const int n = 1 << levels;
  const int64_t nb = m.base.num_vertices, fb = m.base.num_faces;
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (int64_t f = 0; f < fb; ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = m.base.faces[3 * f + k], b = m.base.faces[3 * f + (k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  auto edge_id = [&](int32_t a, int32_t b) {
    return int64_t(std::lower_bound(edges.begin(), edges.end(), std::make_pair(std::min(a, b), std::max(a, b))) -
                   edges.begin());
  };
  // Global ids: base vertices, then n-1 points per base edge (from its smaller
  // end), then the inner points of every face.
  const int64_t edge_base = nb, inner_base = nb + int64_t(edges.size()) * (n - 1);
  const int64_t inner_per_face = int64_t(n - 1) * (n - 2) / 2;
  const int64_t total = inner_base + fb * inner_per_face;
  Remesh out;
  out.vertex_face.assign(total, -1);
  out.vertex_bary.assign(3 * total, 0.0);
  out.faces.reserve(3 * size_t(fb) * n * n);
  std::vector<int32_t> local((n + 1) * (n + 1));
  for (int32_t f = 0; f < fb; ++f) {
    progress.tick(kStage, 0.5 * f / double(fb));
    const int32_t* c = m.base.faces + 3 * f;
    int64_t inner = inner_base + f * inner_per_face;
    auto along = [&](int32_t from, int32_t to, int step) {  // the point `step` from `from` on edge (from, to)
      const int64_t e = edge_id(from, to);
      return edge_base + e * (n - 1) + (from < to ? step : n - step) - 1;
    };
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i + j <= n; ++i) {
        int64_t id;
        if (i == 0 && j == 0)
          id = c[0];
        else if (i == n)
          id = c[1];
        else if (j == n)
          id = c[2];
        else if (j == 0)
          id = along(c[0], c[1], i);
        else if (i + j == n)
          id = along(c[1], c[2], j);
        else if (i == 0)
          id = along(c[2], c[0], n - j);
        else
          id = inner++;
        local[j * (n + 1) + i] = int32_t(id);
        if (out.vertex_face[id] < 0) {  // its parameter point, from the first face that has it
          out.vertex_face[id] = f;
          out.vertex_bary[3 * id] = double(n - i - j) / n;
          out.vertex_bary[3 * id + 1] = double(i) / n;
          out.vertex_bary[3 * id + 2] = double(j) / n;
        }
      }
    auto at = [&](int i, int j) { return local[j * (n + 1) + i]; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        out.faces.insert(out.faces.end(), {at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j < n - 1) out.faces.insert(out.faces.end(), {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  }
  out.vertices.resize(3 * total);
  std::vector<int32_t> home(total);  // the original triangle each vertex lies in
  for (int64_t v = 0; v < total; ++v) {
    progress.poll(kStage, 0.5 + 0.5 * v / double(total));
    const Eigen::Vector3d w(out.vertex_bary[3 * v], out.vertex_bary[3 * v + 1], out.vertex_bary[3 * v + 2]);
    const SurfacePoint s = inverse.locate(out.vertex_face[v], w);
    home[v] = s.face;
    const Vec3 p = s.face < 0 ? Vec3::Constant(NAN) : s.position(m.original);
    for (int k = 0; k < 3; ++k) out.vertices[3 * v + k] = p[k];
  }
  // Creases along the constraint base edges; chain ends (constraint valence
  // other than 2) are corners.
  std::vector<int32_t> valence(nb, 0);
  for (int64_t e = 0; e < num_constraint; ++e) {
    const int32_t u = constraint[2 * e], v = constraint[2 * e + 1];
    ++valence[u], ++valence[v];
    const int64_t id = edge_id(u, v);
    const int32_t lo = std::min(u, v), hi = std::max(u, v);
    int32_t prev = lo;
    for (int s = 1; s < n; ++s) {
      const int32_t cur = int32_t(edge_base + id * (n - 1) + s - 1);
      out.crease_edges.insert(out.crease_edges.end(), {prev, cur});
      prev = cur;
    }
    out.crease_edges.insert(out.crease_edges.end(), {prev, hi});
  }
  for (int32_t v = 0; v < nb; ++v)
    if (valence[v] > 0 && valence[v] != 2) out.corner_vertices.push_back(v);
  out.corner_vertices.insert(out.corner_vertices.end(), extra_corners.begin(), extra_corners.end());
  std::sort(out.corner_vertices.begin(), out.corner_vertices.end());
  out.corner_vertices.erase(std::unique(out.corner_vertices.begin(), out.corner_vertices.end()),
                            out.corner_vertices.end());
  std::unique_ptr<LoopLimit> loop;
  std::vector<double> limit_points;
  if (limit) {
    LoopOptions o;
    for (size_t e = 0; e < out.crease_edges.size(); e += 2) o.creases.push_back({out.crease_edges[e], out.crease_edges[e + 1]});
    o.corners = out.corner_vertices;
    // Fitted, the limit passes near the surface points at the control vertices (loop_smooth.h).
    loop = std::make_unique<LoopLimit>(MeshView{out.vertices.data(), total, out.faces.data(),
                                                int64_t(out.faces.size() / 3)},
                                       o, refine_levels, fit ? kLimitFitSteps : 0);
  }
  if (mend) {  // the vertices of the creases stay on them
    std::vector<char> on_crease(total, 0);
    for (int32_t v : out.crease_edges) on_crease[v] = 1;
    out.folds = untangle(m, inverse, levels, out.vertices, out.faces, out.vertex_face, out.vertex_bary, home, on_crease,
                         progress, loop.get(), &limit_points, index, fit, widen);
  } else if (loop) {
    limit_points = loop->positions(out.vertices);
  }
  if (loop && refine_levels > 0) {  // the refined limit's own points have no parameter points
    out.control_vertices = std::move(out.vertices);
    out.control_faces = std::move(out.faces);
    out.control_vertex_face = std::move(out.vertex_face);
    out.control_vertex_bary = std::move(out.vertex_bary);
    out.faces = loop->faces();
    out.vertex_face.assign(limit_points.size() / 3, -1);
    out.vertex_bary.assign(limit_points.size(), 0.0);
  }
  if (loop) out.vertices = std::move(limit_points);
  return out;
}

}  // namespace ecmaps
