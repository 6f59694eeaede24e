// hierarchy: the level-by-level collapse of §2.2. See hierarchy.h.
#include "ecmaps/hierarchy.h"

#include "ecmaps/vertex_removal.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>
#include <thread>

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
      // {a, b, 0} keeps a where it is and removes b.
      if (kv == VertexKind::Chain && !sharp_chain_turn(mesh_, map_, v, options_.corner_turn_cos))
        options[n++].move = {u, v, 0.0, Vec3::Zero()};
      if (ku == VertexKind::Chain && !sharp_chain_turn(mesh_, map_, u, options_.corner_turn_cos))
        options[n++].move = {v, u, 0.0, Vec3::Zero()};
      if (n == 0) {
        why = Refusal::SharpTurn;
        return false;
      }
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
      // Still true when the move is tried: an edge whose ends are unlocked has
      // the faces and positions around it that it had when ranked.
      m.checked_in_space = true;
      Quadric q = quadrics_[m.a];
      q += quadrics_[m.b];
      const double length = (pb - pa).norm();
      // Every term is relative to the diagonal, so that the order of collapses
      // does not change when the mesh is scaled: the area-weighted quadric error
      // is an area times a squared distance (its root: length^2), the shape and
      // the tie-breaking length terms are lengths. The small length term breaks
      // ties in flat regions in favour of short edges (even sizes).
      options[i].priority = std::sqrt(q.error(m.target)) / (diag_ * diag_) +
                            (options_.shape_weight * length * (1.0 - quality) + 1e-3 * length) / diag_;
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
    // Every edge once: its sorted pair packed in 64 bits, sorted, deduplicated.
    std::vector<uint64_t> edges;
    edges.reserve(3 * size_t(mesh_.num_alive_faces()));
    for (int32_t f = 0; f < mesh_.num_face_slots(); ++f) {
      progress.poll("hierarchy");
      if (!mesh_.face_alive(f)) continue;
      const Face& t = mesh_.face(f);
      for (int k = 0; k < 3; ++k) {
        const uint32_t u = uint32_t(std::min(t[k], t[(k + 1) % 3])), v = uint32_t(std::max(t[k], t[(k + 1) % 3]));
        edges.push_back(uint64_t(u) << 32 | v);
      }
    }
    sort_polled(edges, progress, "hierarchy");
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    // Rank on every core: plan() only reads, and each part keeps its order, so
    // the result does not depend on the thread count.
    const size_t parts = std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 8);
    std::vector<std::vector<Candidate>> part_ranked(parts);
    std::vector<LevelStats> part_stats(parts);
    // Part 0 runs here and polls; a cancel stops the other parts too.
    std::atomic<bool> stop{false};
    auto rank_part = [&](size_t p) {
      const size_t begin = edges.size() * p / parts, end = edges.size() * (p + 1) / parts;
      for (size_t i = begin; i < end && !stop.load(std::memory_order_relaxed); ++i) {
        if (p == 0) progress.poll("hierarchy");
        Candidate c;
        Refusal why = Refusal::None;
        if (plan(int32_t(edges[i] >> 32), int32_t(edges[i] & 0xffffffffu), c, why))
          part_ranked[p].push_back(c);
        else
          ++part_stats[p].refusals[int(why)];
      }
    };
    if (parts == 1 || edges.size() < 4096) {
      for (size_t p = 0; p < parts; ++p) rank_part(p);
    } else {
      std::atomic<size_t> finished{0};
      std::vector<std::exception_ptr> failed(parts);
      std::vector<std::thread> workers;
      for (size_t p = 1; p < parts; ++p)
        workers.emplace_back([&, p] {
          try {
            rank_part(p);
          } catch (...) {  // (out of memory) carried to this thread, never terminate()
            failed[p] = std::current_exception();
          }
          ++finished;
        });
      try {
        rank_part(0);
        // The others may still be at work: wait polling, not blocked in join().
        while (finished.load() < parts - 1) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          progress.tick("hierarchy");
        }
      } catch (...) {
        stop = true;
        for (auto& w : workers) w.join();
        throw;
      }
      for (auto& w : workers) w.join();
      for (const auto& e : failed)
        if (e) std::rethrow_exception(e);
    }
    std::vector<Candidate> ranked;
    ranked.reserve(edges.size());
    for (size_t p = 0; p < parts; ++p) {
      ranked.insert(ranked.end(), part_ranked[p].begin(), part_ranked[p].end());
      for (int r = 0; r < int(Refusal::Count); ++r) stats.refusals[r] += part_stats[p].refusals[r];
    }
    stats.candidates = int64_t(edges.size());
    // Deterministic order: priority, then the edge's vertex ids.
    sort_polled(ranked, progress, "hierarchy", [](const Candidate& x, const Candidate& y) {
      if (x.priority != y.priority) return x.priority < y.priority;
      if (x.move.a != y.move.a) return x.move.a < y.move.a;
      return x.move.b < y.move.b;
    });
    const int32_t lock = level + 1;
    Ring ring;
    for (size_t i = 0; i < ranked.size() && mesh_.num_alive_faces() > target; ++i) {
      const CollapseMove& m = ranked[i].move;
      progress.poll("hierarchy");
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
        half.checked_in_space = true;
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
    throw std::logic_error("invariant broken: Euler characteristic " + std::to_string(chi) +
                           " != " + std::to_string(euler));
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

bool sharp_chain_turn(const CollapseMesh& mesh, const SurfaceMap& map, int32_t v, double corner_turn_cos) {
  if (corner_turn_cos < -1.0 || map.kind(v) != VertexKind::Chain) return false;  // kNoTurnRule
  const auto& chain = map.constraint_neighbours(v);
  const Vec3 in = mesh.position(v) - mesh.position(chain[0]), out = mesh.position(chain[1]) - mesh.position(v);
  const double len = in.norm() * out.norm();
  return len > 0 && in.dot(out) < corner_turn_cos * len;
}

HierarchyResult build_hierarchy(CollapseMesh& mesh, SurfaceMap& map, std::vector<Quadric>& quadrics,
                                const HierarchyOptions& given, double diag, const Progress& progress) {
  HierarchyResult result;
  HierarchyOptions options = given;  // the corner rule may be given up below
  LevelBuilder builder(mesh, map, quadrics, options, diag > 0 ? diag : 1.0);
  const int64_t euler = options.debug_checks ? euler_characteristic(mesh) : 0;
  const int64_t start_faces = mesh.num_alive_faces();
  std::vector<int32_t> removal_locks(options.scheme == Scheme::VertexRemoval ? mesh.num_vertices() : 0, 0);
  for (int level = 0; level < options.max_levels && mesh.num_alive_faces() > options.target_faces; ++level) {
    LevelStats s = options.scheme == Scheme::VertexRemoval
                       ? run_removal_level(mesh, map, options, diag > 0 ? diag : 1.0, level, removal_locks, progress)
                       : builder.run_level(level, options.target_faces, progress, euler);
    if (options.debug_checks && options.scheme == Scheme::VertexRemoval) check_invariants(mesh, map, euler);
    result.levels.push_back(s);
    progress.report("hierarchy", 1.0 - double(mesh.num_alive_faces() - options.target_faces) /
                                           double(std::max<int64_t>(start_faces - options.target_faces, 1)));
    if (s.collapses + s.removals == 0) {
      // Sharp turns of a chain are kept while anything else can go; when
      // nothing else can, the target wins over them.
      if (options.corner_turn_cos < -1.0 || s.refusals[int(Refusal::SharpTurn)] == 0) break;
      options.corner_turn_cos = HierarchyOptions::kNoTurnRule;
      result.released_turn_corners = true;
    }
  }
  result.target_reached = mesh.num_alive_faces() <= options.target_faces;
  return result;
}

}  // namespace ecmaps
