// vertex_removal: triangulations of a removed vertex's hole (MAPS baseline).
// See vertex_removal.h.
#include "ecmaps/vertex_removal.h"

#include "ecmaps/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ecmaps/flatten.h"
#include "ecmaps/level_passes.h"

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

namespace {

// Vertex removal's steps for run_level_passes (level_passes.h).
class RemovalLevel {
 public:
  using Key = int32_t;  // a live vertex
  struct Candidate {
    double priority = 0;         // set once ranked (below)
    double area = 0, curvature = 0;  // MAPS' terms: the star's area, its angle defect
    int32_t v = -1;
  };

  RemovalLevel(CollapseMesh& mesh, SurfaceMap& map, const HierarchyOptions& options, double diag, int32_t lock,
               std::vector<int32_t>& locked)
      : mesh_(mesh), map_(map), options_(options), diag_(diag), lock_(lock), locked_(locked) {}

  void list(std::vector<Key>& vertices, const Progress& progress) const {
    for (int32_t v = 0; v < mesh_.num_vertices(); ++v) {
      progress.poll("hierarchy");
      if (mesh_.vertex_alive(v)) vertices.push_back(v);
    }
  }
  bool plan(Key v, Candidate& out, Refusal& why) const {
    if (map_.constraints().kind(v) == VertexKind::Corner) {  // §2.5: corners are never removed
      why = Refusal::FeatureRule;
      return false;
    }
    out.v = v;
    priority_terms(mesh_, v, out.area, out.curvature);
    return true;
  }
  // MAPS' area and curvature terms, each against the level's largest.
  void ranked(std::vector<Candidate>& ranked) const {
    double max_area = 0, max_curvature = 0;
    for (const Candidate& c : ranked) {
      max_area = std::max(max_area, c.area);
      max_curvature = std::max(max_curvature, c.curvature);
    }
    for (Candidate& c : ranked)
      c.priority = (max_area > 0 ? c.area / max_area : 0.0) + (max_curvature > 0 ? c.curvature / max_curvature : 0.0);
  }
  static bool before(const Candidate& x, const Candidate& y) {
    return x.priority != y.priority ? x.priority < y.priority : x.v < y.v;
  }
  // Every removal in priority order, on one thread.
  double perform(const std::vector<Candidate>& ranked, LevelStats& stats, const Progress& progress) {
    for (const Candidate& c : ranked) {
      if (mesh_.num_alive_faces() <= options_.target_faces) break;
      progress.poll("hierarchy");
      if (locked_[c.v] == lock_ || !mesh_.vertex_alive(c.v)) continue;
      remove(c.v, stats);
    }
    return 0.0;  // nothing in parallel
  }

 private:
  // v's hole triangulated (the best of MAPS' rating) and the removal tried;
  // on success its ring is locked: this level's removals are independent.
  void remove(int32_t v, LevelStats& stats) {
    if (const Refusal kept = kept_chain_vertex(mesh_, map_, v, options_); kept != Refusal::None) {  // hierarchy.h
      ++stats.refusals[int(kept)];
      return;
    }
    if (!map_.removal_chart(mesh_, v, ring, z)) {
      ++stats.refusals[int(Refusal::Topology)];
      return;
    }
    // The hole's polygons: the whole ring, or the two sides of a chain a - v - b
    // (an open ring: the boundary closes it, from its last vertex to its first).
    std::vector<std::vector<int>> holes;
    const std::vector<int32_t>& chain = map_.constraints().neighbours(v);
    const int n = int(ring.verts.size());
    if (ring.closed && chain.size() == 2) {
      const int ia = ring.index_of(chain[0]), ib = ring.index_of(chain[1]);
      if (ia < 0 || ib < 0) {
        ++stats.refusals[int(Refusal::Topology)];
        return;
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
      for (int32_t f : mesh_.vertex_faces(ring.verts[i])) {
        const Face& t = mesh_.face(f);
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
      const Face& t = mesh_.face(f);
      star += (mesh_.position(t[1]) - mesh_.position(t[0])).cross(mesh_.position(t[2]) - mesh_.position(t[0]));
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
        const Vec3 &p = mesh_.position(ring.verts[i]), &q = mesh_.position(ring.verts[j]),
                   &r = mesh_.position(ring.verts[k]);
        const Vec3 normal = (q - p).cross(r - p);
        if (normal.dot(star) < options_.min_normal_cos * normal.norm() * star.norm() || !(normal.norm() > 0))
          return std::numeric_limits<double>::infinity();
        const double distance = normal.norm() > 0 ? std::abs(normal.normalized().dot(mesh_.position(v) - p)) : 0.0;
        return options_.shape_weight * (1.0 - quality(p, q, r)) + distance / diag_;
      };
      const TriangulationChoice choice = best_triangulation(int(hole.size()), score, options_.max_valence);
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
      return;
    }
    const Refusal r = map_.try_remove(mesh_, v, fill, options_.min_normal_cos);
    if (r != Refusal::None) {
      ++stats.refusals[int(r)];
      return;
    }
    ++stats.removals;
    for (int32_t x : ring.verts) locked_[x] = lock_;
  }

  CollapseMesh& mesh_;
  SurfaceMap& map_;
  const HierarchyOptions& options_;
  const double diag_;
  const int32_t lock_;
  std::vector<int32_t>& locked_;
  Ring ring;  // scratch kept from one removal to the next
  std::vector<Vec2> z;
  std::vector<Face> fill;
};

}  // namespace

LevelStats run_removal_level(CollapseMesh& mesh, SurfaceMap& map, const HierarchyOptions& options, double diag,
                             int level, std::vector<int32_t>& locked, const Progress& progress) {
  RemovalLevel scheme(mesh, map, options, diag, level + 1, locked);
  return run_level_passes(scheme, mesh, progress, options.threads);
}

}  // namespace ecmaps
