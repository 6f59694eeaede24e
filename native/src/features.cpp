// features: feature edges, boundary edges and vertex kinds (paper §2.5).
#include "ecmaps/features.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ecmaps {

FeatureGraph build_features(const MeshView& m, const FeatureOptions& options, const Progress& progress) {
  // Undirected edges with their faces (at most two after validation): the
  // half-edges keyed by their sorted ends, sorted by their lower end first
  // (a map is 5x slower here, a global sort 3x).
  std::vector<std::pair<uint64_t, int32_t>> half(3 * size_t(m.num_faces));
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("features");
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = uint32_t(m.faces[3 * f + k]), v = uint32_t(m.faces[3 * f + (k + 1) % 3]);
      half[3 * f + k] = {uint64_t(std::min(u, v)) << 32 | std::max(u, v), int32_t(f)};
    }
  }
  sort_by_vertex(half, m.num_vertices, [](const std::pair<uint64_t, int32_t>& h) { return h.first >> 32; }, progress,
                 "features");
  struct EdgeFaces {
    std::pair<int32_t, int32_t> e;
    std::array<int64_t, 2> faces;
  };
  std::vector<EdgeFaces> edge_faces;
  edge_faces.reserve(half.size() / 2 + 1);
  for (size_t i = 0; i < half.size();) {
    size_t j = i;
    while (j < half.size() && half[j].first == half[i].first) ++j;
    edge_faces.push_back({{int32_t(half[i].first >> 32), int32_t(half[i].first & 0xffffffffu)},
                          {half[i].second, j - i > 1 ? half[i + 1].second : -1}});
    i = j;
  }
  auto normal = [&](int64_t f) {
    Face t = m.face(f);
    return (m.vertex(t[1]) - m.vertex(t[0])).cross(m.vertex(t[2]) - m.vertex(t[0])).normalized().eval();
  };

  FeatureGraph g;
  g.constraint_neighbours.resize(m.num_vertices);
  std::vector<std::pair<int32_t, int32_t>> constraint;
  for (const auto& [e, fs] : edge_faces) {
    progress.poll("features");
    if (fs[1] < 0) {
      constraint.push_back(e);
      ++g.boundary_edges;
    } else if (!is_off(options.angle_degrees)) {
      double c = std::clamp(normal(fs[0]).dot(normal(fs[1])), -1.0, 1.0);
      if (std::acos(c) > options.angle_degrees * M_PI / 180.0) {
        constraint.push_back(e);
        ++g.feature_edges;
      }
    }
  }
  std::vector<std::pair<int32_t, int32_t>> missing;
  for (const auto& pair : options.edges) {
    auto e = std::make_pair(std::min(pair[0], pair[1]), std::max(pair[0], pair[1]));
    auto it = std::lower_bound(edge_faces.begin(), edge_faces.end(), e,
                               [](const EdgeFaces& x, const std::pair<int32_t, int32_t>& key) { return x.e < key; });
    if (it == edge_faces.end() || it->e != e) {
      missing.push_back({pair[0], pair[1]});
    } else if (it->faces[1] >= 0) {  // a boundary edge is a constraint already
      constraint.push_back(e);
      ++g.feature_edges;
    }
  }
  if (!missing.empty()) {
    std::ostringstream s;
    s << "invalid feature edge: " << missing.size() << " listed feature edges are not edges of the mesh (first: ";
    for (size_t i = 0; i < std::min<size_t>(missing.size(), 5); ++i)
      s << (i ? ", " : "") << "(" << missing[i].first << ", " << missing[i].second << ")";
    s << (missing.size() > 5 ? ", ...)" : ")");
    throw InvalidMeshError(s.str());
  }
  std::sort(constraint.begin(), constraint.end());
  constraint.erase(std::unique(constraint.begin(), constraint.end()), constraint.end());
  g.feature_edges = int64_t(constraint.size()) - g.boundary_edges;
  for (const auto& [u, v] : constraint) {
    g.constraint_neighbours[u].push_back(v);
    g.constraint_neighbours[v].push_back(u);
  }
  g.kind.resize(m.num_vertices);
  for (int64_t v = 0; v < m.num_vertices; ++v) {
    g.kind[v] = kind_from_degree(g.constraint_neighbours[v].size());
    g.corners += g.kind[v] == VertexKind::Corner;
  }
  return g;
}

}  // namespace ecmaps
