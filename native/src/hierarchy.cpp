// hierarchy: the level-by-level collapse of §2.2. See hierarchy.h.
#include "ecmaps/hierarchy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace ecmaps {
namespace {

struct Candidate {
  double priority = 0;
  CollapseMove move;
};

class LevelBuilder {
 public:
  LevelBuilder(CollapseMesh& mesh, SurfaceMap& map, std::vector<Quadric>& q, const HierarchyOptions& o, double diag)
      : mesh_(mesh), map_(map), quadrics_(q), options_(o), diag_(diag), locked_(mesh.num_vertices(), 0) {}

  // Plans the best collapse of edge (u, v) under the kind rules; false when the
  // rules or the geometry forbid every way of collapsing it.
  bool plan(int32_t u, int32_t v, Candidate& out, Refusal& why) const {
    VertexKind ku = map_.kind(u), kv = map_.kind(v);
    bool along = map_.is_constraint_edge(u, v);
    Candidate options[2];
    int n = 0;
    if (ku == VertexKind::Interior && kv == VertexKind::Interior) {
      Quadric q = quadrics_[u];
      q += quadrics_[v];
      double t = q.best_ratio(mesh_.position(u), mesh_.position(v));
      options[n++].move = {u, v, t, Vec3::Zero()};
    } else if (kv == VertexKind::Interior) {
      options[n++].move = {u, v, 0.0, Vec3::Zero()};
    } else if (ku == VertexKind::Interior) {
      options[n++].move = {v, u, 0.0, Vec3::Zero()};
    } else if (along && !(ku == VertexKind::Corner && kv == VertexKind::Corner)) {
      if (kv == VertexKind::Chain) options[n++].move = {u, v, 0.0, Vec3::Zero()};
      if (ku == VertexKind::Chain) options[n++].move = {v, u, 0.0, Vec3::Zero()};
    } else {
      why = Refusal::FeatureRule;
      return false;
    }
    bool any = false;
    for (int i = 0; i < n; ++i) {
      CollapseMove& m = options[i].move;
      const Vec3 &pa = mesh_.position(m.a), &pb = mesh_.position(m.b);
      m.target = pa + m.t * (pb - pa);
      double quality;
      if (!mesh_.collapsed_triangles_ok(m.a, m.b, m.target, options_.min_normal_cos, quality)) continue;
      Quadric q = quadrics_[m.a];
      q += quadrics_[m.b];
      const double length = (pb - pa).norm();
      // Both terms are lengths relative to the diagonal; the small length term
      // breaks ties in flat regions in favour of short edges (even sizes).
      options[i].priority =
          (std::sqrt(q.error(m.target)) + options_.shape_weight * length * (1.0 - quality) + 1e-3 * length) / diag_;
      if (!any || options[i].priority < out.priority) out = options[i];
      any = true;
    }
    if (!any) why = Refusal::Flip3D;
    return any;
  }

  LevelStats run_level(int level, int64_t target, const Progress& progress, int64_t euler) {
    LevelStats stats;
    auto start = std::chrono::steady_clock::now();
    stats.faces_before = mesh_.num_alive_faces();
    std::vector<std::pair<int32_t, int32_t>> edges;
    edges.reserve(3 * size_t(mesh_.num_alive_faces()) / 2 + 16);
    for (int32_t f = 0; f < mesh_.num_face_slots(); ++f) {
      if (!mesh_.face_alive(f)) continue;
      const Face& t = mesh_.face(f);
      for (int k = 0; k < 3; ++k) {
        int32_t u = t[k], v = t[(k + 1) % 3];
        int32_t shared[2];
        // Each inner edge once (from its u < v side), each boundary edge once.
        if (u < v || mesh_.shared_faces(u, v, shared) == 1) edges.push_back({std::min(u, v), std::max(u, v)});
      }
    }
    std::vector<Candidate> ranked;
    ranked.reserve(edges.size());
    for (const auto& [u, v] : edges) {
      Candidate c;
      Refusal why = Refusal::None;
      if (plan(u, v, c, why)) ranked.push_back(c);
      else ++stats.refusals[int(why)];
    }
    stats.candidates = int64_t(edges.size());
    // Deterministic order: priority, then the edge's vertex ids.
    std::sort(ranked.begin(), ranked.end(), [](const Candidate& x, const Candidate& y) {
      if (x.priority != y.priority) return x.priority < y.priority;
      if (x.move.a != y.move.a) return x.move.a < y.move.a;
      return x.move.b < y.move.b;
    });
    const int32_t lock = level + 1;
    Ring ring;
    for (size_t i = 0; i < ranked.size() && mesh_.num_alive_faces() > target; ++i) {
      const CollapseMove& m = ranked[i].move;
      if (locked_[m.a] == lock || locked_[m.b] == lock) continue;
      Refusal r = map_.try_collapse(mesh_, m, options_.min_normal_cos);
      // A full collapse whose V* folds the map may still go through with V* at
      // either end (a half-edge collapse of the same edge).
      CollapseMove done = m;
      for (int end = 0; r != Refusal::None && r != Refusal::Topology && m.t > 0 && end < 2; ++end) {
        CollapseMove half = end == 0 ? CollapseMove{m.a, m.b, 0.0, mesh_.position(m.a)}
                                     : CollapseMove{m.b, m.a, 0.0, mesh_.position(m.b)};
        double quality;
        if (!mesh_.collapsed_triangles_ok(half.a, half.b, half.target, options_.min_normal_cos, quality)) continue;
        if (map_.try_collapse(mesh_, half, options_.min_normal_cos) == Refusal::None) {
          r = Refusal::None;
          done = half;
          ++stats.half_collapse_retries;
        }
      }
      if (r != Refusal::None) {
        ++stats.refusals[int(r)];
        continue;
      }
      ++stats.collapses;
      stats.half_collapses += done.t == 0.0;
      quadrics_[done.a] += quadrics_[done.b];
      // R_e: every edge with an end in the closed 1-ring of V* waits for the next level.
      locked_[done.a] = lock;
      for (int32_t f : mesh_.vertex_faces(done.a))
        for (int32_t w : mesh_.face(f)) locked_[w] = lock;
      if (options_.debug_checks) check_invariants(mesh_, map_, euler);
      if (stats.collapses % 4096 == 0)
        progress.report("hierarchy", double(mesh_.num_alive_faces()) / double(std::max<int64_t>(stats.faces_before, 1)));
    }
    stats.faces_after = mesh_.num_alive_faces();
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return stats;
  }

 private:
  CollapseMesh& mesh_;
  SurfaceMap& map_;
  std::vector<Quadric>& quadrics_;
  const HierarchyOptions& options_;
  const double diag_;
  std::vector<int32_t> locked_;
};

}  // namespace

int64_t euler_characteristic(const CollapseMesh& mesh) {
  int64_t v = 0, e2 = 0, f = mesh.num_alive_faces();
  for (int32_t i = 0; i < mesh.num_vertices(); ++i) {
    if (!mesh.vertex_alive(i)) continue;
    ++v;
    Ring r;
    if (mesh.ring(i, r)) e2 += int64_t(r.verts.size());
  }
  return v - e2 / 2 + f;  // every edge is in the rings of both its ends
}

void check_invariants(const CollapseMesh& mesh, const SurfaceMap& map, int64_t euler) {
  Ring r;
  for (int32_t v = 0; v < mesh.num_vertices(); ++v)
    if (mesh.vertex_alive(v) && !mesh.ring(v, r))
      throw std::logic_error("invariant broken: working vertex " + std::to_string(v) + " is not manifold");
  int64_t chi = euler_characteristic(mesh);
  if (chi != euler)
    throw std::logic_error("invariant broken: Euler characteristic " + std::to_string(chi) + " != " +
                           std::to_string(euler));
  for (int64_t i = 0; i < int64_t(mesh.num_vertices()); ++i) {
    int32_t f = map.point_face(i);
    if (f < 0) {
      int32_t v = map.vertex_of(i);
      if (v >= 0 && !mesh.vertex_alive(v))
        throw std::logic_error("invariant broken: original vertex " + std::to_string(i) + " sits on a dead vertex");
      continue;
    }
    const auto& w = map.point_bary(i);
    if (!mesh.face_alive(f) || w.minCoeff() < 0 || w.maxCoeff() > 1 || std::abs(w.sum() - 1) > 1e-12)
      throw std::logic_error("invariant broken: original vertex " + std::to_string(i) + " has no valid location");
  }
}

HierarchyResult build_hierarchy(CollapseMesh& mesh, SurfaceMap& map, std::vector<Quadric>& quadrics,
                                const HierarchyOptions& options, double diag, const Progress& progress) {
  HierarchyResult result;
  LevelBuilder builder(mesh, map, quadrics, options, diag > 0 ? diag : 1.0);
  const int64_t euler = options.debug_checks ? euler_characteristic(mesh) : 0;
  const int64_t start_faces = mesh.num_alive_faces();
  for (int level = 0; level < options.max_levels && mesh.num_alive_faces() > options.target_faces; ++level) {
    LevelStats s = builder.run_level(level, options.target_faces, progress, euler);
    result.levels.push_back(s);
    progress.report("hierarchy", 1.0 - double(mesh.num_alive_faces() - options.target_faces) /
                                           double(std::max<int64_t>(start_faces - options.target_faces, 1)));
    if (s.collapses == 0) break;
  }
  result.target_reached = mesh.num_alive_faces() <= options.target_faces;
  return result;
}

}  // namespace ecmaps
