// vertex_removal: triangulations of a removed vertex's hole (MAPS baseline).
// See vertex_removal.h.
#include "ecmaps/vertex_removal.h"

#include "ecmaps/geometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "ecmaps/flatten.h"

namespace ecmaps {
namespace {

// All triangulations of the sub-polygon i..j (consecutive positions), appended
// to out; the triangle (i, k, j) holds the edge (i, j).
void triangulate(int i, int j, std::vector<Triangulation>& out) {
  if (j - i < 2) {
    out.push_back({});
    return;
  }
  for (int k = i + 1; k < j; ++k) {
    std::vector<Triangulation> left, right;
    triangulate(i, k, left);
    triangulate(k, j, right);
    for (const Triangulation& l : left)
      for (const Triangulation& r : right) {
        Triangulation t = l;
        t.insert(t.end(), r.begin(), r.end());
        t.push_back({i, k, j});
        out.push_back(std::move(t));
      }
  }
}

}  // namespace

std::vector<Triangulation> triangulations(int n) {
  std::vector<Triangulation> out;
  if (n >= 3) triangulate(0, n - 1, out);
  return out;
}

int64_t catalan(int k) {
  int64_t c = 1;  // C(k+1) = C(k) * 2 (2k + 1) / (k + 2), exact in integers
  for (int i = 0; i < k; ++i) c = c * 2 * (2 * i + 1) / (i + 2);
  return c;
}

TriangulationChoice best_triangulation(int n, const std::function<double(int, int, int)>& score, int max_valence) {
  TriangulationChoice best;
  best.score = std::numeric_limits<double>::infinity();
  if (n < 3) return best;
  if (n <= max_valence) {
    for (const Triangulation& t : triangulations(n)) {
      ++best.rated;
      double s = 0;
      for (const auto& tri : t) s += score(tri[0], tri[1], tri[2]);
      if (s < best.score) best.score = s, best.triangles = t;
    }
    return best;
  }
  // Greedy: cut the best-scoring ear (three consecutive corners) until a
  // triangle is left; n - 2 cuts, each rating the remaining ears.
  best.greedy = true;
  best.score = 0;
  std::vector<int> ring(n);
  for (int i = 0; i < n; ++i) ring[i] = i;
  while (ring.size() > 3) {
    const int m = int(ring.size());
    int pick = -1;
    double pick_score = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i) {
      const double s = score(ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
      if (s < pick_score) pick_score = s, pick = i;
    }
    ++best.rated;
    if (pick < 0) {  // every ear forbidden
      best.score = std::numeric_limits<double>::infinity();
      best.triangles.clear();
      return best;
    }
    best.triangles.push_back({ring[(pick + m - 1) % m], ring[pick], ring[(pick + 1) % m]});
    best.score += pick_score;
    ring.erase(ring.begin() + pick);
  }
  best.score += score(ring[0], ring[1], ring[2]);
  best.triangles.push_back({ring[0], ring[1], ring[2]});
  return best;
}

namespace {

// The triangle (a, b, c)'s shape: 4 sqrt(3) area / sum of squared edges, 1 for
// an equilateral triangle.
double quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  return shape_quality(area_normal(a, b, c).norm(), squared_edges(a, b, c));
}

// MAPS' priority terms of v: its star's area and its curvature (angle defect).
void priority_terms(const CollapseMesh& mesh, int32_t v, double& area, double& curvature) {
  area = 0;
  double angles = 0;
  for (int32_t f : mesh.vertex_faces(v)) {
    const Face& t = mesh.face(f);
    const int c = corner_of(t, v);
    const Vec3 a = mesh.position(t[(c + 1) % 3]) - mesh.position(v), b = mesh.position(t[(c + 2) % 3]) - mesh.position(v);
    area += 0.5 * a.cross(b).norm();
    angles += std::atan2(a.cross(b).norm(), a.dot(b));
  }
  curvature = std::abs((mesh.is_boundary_vertex(v) ? M_PI : 2 * M_PI) - angles);
}

}  // namespace

LevelStats run_removal_level(CollapseMesh& mesh, SurfaceMap& map, const HierarchyOptions& options, double diag,
                             int level, std::vector<int32_t>& locked, const Progress& progress) {
  LevelStats stats;
  const auto start = std::chrono::steady_clock::now();
  stats.faces_before = mesh.num_alive_faces();
  // Rank: MAPS' area and curvature terms, each against the level's largest.
  struct Candidate {
    double priority;
    int32_t v;
  };
  std::vector<Candidate> ranked;
  std::vector<std::pair<double, double>> terms;
  double max_area = 0, max_curvature = 0;
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
    progress.poll("hierarchy");
    if (!mesh.vertex_alive(v)) continue;
    if (map.constraints().kind(v) == VertexKind::Corner) {  // §2.5: corners are never removed
      ++stats.refusals[int(Refusal::FeatureRule)];
      continue;
    }
    double a, k;
    priority_terms(mesh, v, a, k);
    ranked.push_back({0.0, v});
    terms.push_back({a, k});
    max_area = std::max(max_area, a), max_curvature = std::max(max_curvature, k);
  }
  for (size_t i = 0; i < ranked.size(); ++i)
    ranked[i].priority = (max_area > 0 ? terms[i].first / max_area : 0.0) +
                         (max_curvature > 0 ? terms[i].second / max_curvature : 0.0);
  stats.candidates = int64_t(ranked.size());
  const auto rated = std::chrono::steady_clock::now();
  sort_polled(ranked, progress, "hierarchy", [](const Candidate& x, const Candidate& y) {
    return x.priority != y.priority ? x.priority < y.priority : x.v < y.v;
  });
  const auto sorted = std::chrono::steady_clock::now();
  const int32_t lock = level + 1;
  Ring ring;
  std::vector<Vec2> z;
  std::vector<Face> fill;
  for (const Candidate& c : ranked) {
    if (mesh.num_alive_faces() <= options.target_faces) break;
    progress.poll("hierarchy");
    const int32_t v = c.v;
    if (locked[v] == lock || !mesh.vertex_alive(v)) continue;
    if (const Refusal kept = kept_chain_vertex(mesh, map, v, options); kept != Refusal::None) {  // hierarchy.h
      ++stats.refusals[int(kept)];
      continue;
    }
    if (!map.removal_chart(mesh, v, ring, z)) {
      ++stats.refusals[int(Refusal::Topology)];
      continue;
    }
    // The hole's polygons: the whole ring, or the two sides of a chain a - v - b
    // (an open ring: the boundary closes it, from its last vertex to its first).
    std::vector<std::vector<int>> holes;
    const std::vector<int32_t>& chain = map.constraints().neighbours(v);
    const int n = int(ring.verts.size());
    if (ring.closed && chain.size() == 2) {
      const int ia = ring.index_of(chain[0]), ib = ring.index_of(chain[1]);
      if (ia < 0 || ib < 0) {
        ++stats.refusals[int(Refusal::Topology)];
        continue;
      }
      for (const auto& [from, to] : {std::pair<int, int>{ia, ib}, std::pair<int, int>{ib, ia}}) {
        std::vector<int> side;
        for (int i = from;; i = (i + 1) % n) {
          side.push_back(i);
          if (i == to) break;
        }
        holes.push_back(side);
      }
    } else {
      std::vector<int> all(n);
      for (int i = 0; i < n; ++i) all[i] = i;
      holes.push_back(all);
    }
    // Ring vertices already joined by an edge outside v's star: a triangle
    // using that pair as a new edge would give it three faces.
    std::vector<char> joined(size_t(n) * n, 0);
    for (int i = 0; i < n; ++i)
      for (int32_t f : mesh.vertex_faces(ring.verts[i])) {
        const Face& t = mesh.face(f);
        if (corner_of(t, v) >= 0) continue;
        for (int32_t w : t) {
          const int j = ring.index_of(w);
          if (j >= 0 && j != i) joined[size_t(i) * n + j] = joined[size_t(j) * n + i] = 1;
        }
      }
    auto ring_edge = [&](int i, int j) {
      return (j == (i + 1) % n || i == (j + 1) % n) && (ring.closed || std::abs(i - j) == 1);
    };
    // v's star normal: a triangle turned against it (as try_remove refuses) is forbidden here too.
    Vec3 star = Vec3::Zero();
    for (int32_t f : ring.faces) {
      const Face& t = mesh.face(f);
      star += (mesh.position(t[1]) - mesh.position(t[0])).cross(mesh.position(t[2]) - mesh.position(t[0]));
    }
    fill.clear();
    bool ok = true;
    for (const std::vector<int>& hole : holes) {
      if (hole.size() < 3) {  // the chain's two ends are neighbours already
        ok = false;
        break;
      }
      auto score = [&](int a, int b, int d) {
        const int i = hole[a], j = hole[b], k = hole[d];
        if (!(orient2d(z[i], z[j], z[k]) > 0)) return std::numeric_limits<double>::infinity();
        for (const auto& [x, y] : {std::pair<int, int>{i, j}, {j, k}, {k, i}})
          if (!ring_edge(x, y) && joined[size_t(x) * n + y]) return std::numeric_limits<double>::infinity();
        const Vec3 &p = mesh.position(ring.verts[i]), &q = mesh.position(ring.verts[j]), &r = mesh.position(ring.verts[k]);
        const Vec3 normal = (q - p).cross(r - p);
        if (normal.dot(star) < options.min_normal_cos * normal.norm() * star.norm() || !(normal.norm() > 0))
          return std::numeric_limits<double>::infinity();
        const double distance = normal.norm() > 0 ? std::abs(normal.normalized().dot(mesh.position(v) - p)) : 0.0;
        return options.shape_weight * (1.0 - quality(p, q, r)) + distance / diag;
      };
      const TriangulationChoice choice = best_triangulation(int(hole.size()), score, options.max_valence);
      stats.triangulations_rated += choice.rated;
      stats.greedy_holes += choice.greedy;
      if (!std::isfinite(choice.score)) {
        ok = false;
        break;
      }
      for (const auto& t : choice.triangles)
        fill.push_back({ring.verts[hole[t[0]]], ring.verts[hole[t[1]]], ring.verts[hole[t[2]]]});
    }
    if (!ok) {
      ++stats.refusals[int(Refusal::Inverted2D)];
      continue;
    }
    const Refusal r = map.try_remove(mesh, v, fill, options.min_normal_cos);
    if (r != Refusal::None) {
      ++stats.refusals[int(r)];
      continue;
    }
    ++stats.removals;
    for (int32_t x : ring.verts) locked[x] = lock;  // this level's removals are independent
  }
  stats.faces_after = mesh.num_alive_faces();
  const auto end = std::chrono::steady_clock::now();
  stats.seconds = seconds_between(start, end);
  stats.phase_seconds.rank = seconds_between(start, rated);
  stats.phase_seconds.sort = seconds_between(rated, sorted);
  stats.phase_seconds.sequential = seconds_between(sorted, end);
  return stats;
}

}  // namespace ecmaps
