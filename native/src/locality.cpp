// locality: a Morton order of the mesh for the hierarchy's memory access. See locality.h.
#include "ecmaps/locality.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ecmaps {
namespace {

// The 21 low bits of x, spread to every third bit of 63.
uint64_t spread_bits(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

SpatialOrder spatial_order(const MeshView& mesh) {
  const int64_t n = mesh.num_vertices, m = mesh.num_faces;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (int64_t v = 0; v < n; ++v) lo = lo.cwiseMin(mesh.vertex(v)), hi = hi.cwiseMax(mesh.vertex(v));
  const double extent = std::max((hi - lo).maxCoeff(), 1e-300);
  std::vector<std::pair<uint64_t, int32_t>> code(n);
  const bool keep = n < kSpatialOrderMinVertices;
  for (int64_t v = 0; v < n && !keep; ++v) {
    uint64_t c = 0;
    for (int k = 0; k < 3; ++k) {
      const double t = std::clamp((mesh.vertex(v)[k] - lo[k]) / extent, 0.0, 1.0);  // validated: finite
      c |= spread_bits(uint64_t(t * double((1 << 21) - 1))) << k;
    }
    code[v] = {c, int32_t(v)};
  }
  if (keep)
    for (int64_t v = 0; v < n; ++v) code[v] = {0, int32_t(v)};
  else
    std::sort(code.begin(), code.end());
  SpatialOrder o;
  o.vertex_order.resize(n);
  o.vertex_rank.resize(n);
  o.vertices.resize(3 * n);
  for (int64_t k = 0; k < n; ++k) {
    const int32_t v = code[k].second;
    o.vertex_order[k] = v;
    o.vertex_rank[v] = int32_t(k);
    for (int c = 0; c < 3; ++c) o.vertices[3 * k + c] = mesh.vertices[3 * v + c];
  }
  // Faces by their lowest new corner id, a counting sort (stable).
  std::vector<int64_t> start(n + 1, 0);
  auto lowest = [&](int64_t f) {
    if (keep) return int32_t(0);  // all in one bucket: the caller's order
    return std::min({o.vertex_rank[mesh.faces[3 * f]], o.vertex_rank[mesh.faces[3 * f + 1]],
                     o.vertex_rank[mesh.faces[3 * f + 2]]});
  };
  for (int64_t f = 0; f < m; ++f) ++start[lowest(f) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  o.face_order.resize(m);
  for (int64_t f = 0; f < m; ++f) o.face_order[start[lowest(f)]++] = int32_t(f);
  o.faces.resize(3 * m);
  for (int64_t j = 0; j < m; ++j)
    for (int c = 0; c < 3; ++c) o.faces[3 * j + c] = o.vertex_rank[mesh.faces[3 * int64_t(o.face_order[j]) + c]];
  return o;
}

FeatureGraph reordered(const FeatureGraph& g, const SpatialOrder& o) {
  FeatureGraph r;
  r.feature_edges = g.feature_edges, r.boundary_edges = g.boundary_edges, r.corners = g.corners;
  const size_t n = o.vertex_order.size();
  r.kind.resize(n);
  r.constraint_neighbours.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const int32_t v = o.vertex_order[k];
    r.kind[k] = g.kind[v];
    for (int32_t w : g.constraint_neighbours[v]) r.constraint_neighbours[k].push_back(o.vertex_rank[w]);
  }
  return r;
}

}  // namespace ecmaps
