// hierarchy: the level-by-level collapse of §2.2. See hierarchy.h.
#include "ecmaps/hierarchy.h"

#include "ecmaps/level_passes.h"
#include "ecmaps/threads.h"
#include "ecmaps/vertex_removal.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <sstream>
#include <thread>
#include <unordered_map>

namespace ecmaps {
namespace {

// The collapse rules by vertex kind (hierarchy.h; §2.5, docs/DESIGN.md
// decision 7), indexed [kind of u][kind of v][edge (u, v) on a chain].
enum class Rule : uint8_t {
  Full,       // V* on the edge, at the quadric's best ratio
  RemoveV,    // half-edge collapse of v into u
  RemoveU,    // half-edge collapse of u into v
  EitherEnd,  // along a chain: either chain end may go (the better one is ranked)
  Refuse      // corners never move; chains only shorten along themselves
};
constexpr Rule kRules[3][3][2] = {
    // v: Interior                 Chain                                Corner
    {{Rule::Full, Rule::Full}, {Rule::RemoveU, Rule::RemoveU}, {Rule::RemoveU, Rule::RemoveU}},       // u Interior
    {{Rule::RemoveV, Rule::RemoveV}, {Rule::Refuse, Rule::EitherEnd}, {Rule::Refuse, Rule::RemoveU}},  // u Chain
    {{Rule::RemoveV, Rule::RemoveV}, {Rule::Refuse, Rule::RemoveV}, {Rule::Refuse, Rule::Refuse}},     // u Corner
};

class LevelBuilder {
 public:
  // A ranked edge, kept small (a level ranks every edge): the move's V* is
  // a + t (b - a), computed again when it is tried (move_of).
  struct Candidate {
    double priority = 0, t = 0;
    int32_t a = -1, b = -1;
  };

  LevelBuilder(CollapseMesh& mesh, SurfaceMap& map, std::vector<Quadric>& q, const HierarchyOptions& o, double diag)
      : mesh_(mesh),
        map_(map),
        quadrics_(q),
        options_(o),
        diag_(diag),
        locked_(mesh.num_vertices(), 0),
        version_(mesh.num_vertices(), 0) {}

  // Plans the best collapse of edge (u, v) under the kind rules; false when the
  // rules or the geometry forbid every way of collapsing it.
  // How edge (u, v) may collapse, by its ends' kinds (kRules).
  Rule rule_of(int32_t u, int32_t v) const {
    const ConstraintGraph& k = map_.constraints();
    return kRules[int(k.kind(u))][int(k.kind(v))][k.has_edge(u, v)];
  }

  bool plan(int32_t u, int32_t v, Candidate& out, Refusal& why) const {
    const Rule rule = rule_of(u, v);
    struct Option {
      double priority = 0;
      CollapseMove move;
    } options[2];
    int n = 0;
    // Q(V*) = Q_u + Q_v for every way (the sum is the same in either order).
    Quadric q = quadrics_[u];
    q += quadrics_[v];
    if (rule == Rule::Full) {
      options[n++].move = {u, v, q.best_ratio(mesh_.position(u), mesh_.position(v)), Vec3::Zero()};
    }
    // {a, b, 0} keeps a where it is and removes b; a chain vertex kept for
    // now (a sharp turn, a boundary that would stray) stays.
    Refusal kept = Refusal::None;
    auto sharp = [&](int32_t w) {
      const Refusal r = kept_chain_vertex(mesh_, map_, w, options_);
      if (r != Refusal::None) kept = r;
      return r != Refusal::None;
    };
    const bool sharp_u = (rule == Rule::RemoveU || rule == Rule::EitherEnd) && sharp(u);
    const bool sharp_v = (rule == Rule::RemoveV || rule == Rule::EitherEnd) && sharp(v);
    if ((rule == Rule::RemoveV || rule == Rule::EitherEnd) && !sharp_v) options[n++].move = {u, v, 0.0, Vec3::Zero()};
    if ((rule == Rule::RemoveU || rule == Rule::EitherEnd) && !sharp_u) options[n++].move = {v, u, 0.0, Vec3::Zero()};
    if (n == 0) {
      why = rule == Rule::Refuse ? Refusal::FeatureRule : kept;
      return false;
    }
    bool any = false;
    for (int i = 0; i < n; ++i) {
      CollapseMove& m = options[i].move;
      const Vec3 &pa = mesh_.position(m.a), &pb = mesh_.position(m.b);
      m.target = pa + m.t * (pb - pa);
      double quality;
      // A full collapse (the one way of its edge) is ranked by shape alone; the
      // turn of its normals is tried if the edge is reached unlocked
      // (move_of), which refuses it there as it would have been refused here.
      // Where the ends are chain vertices the turn decides between the ways.
      const bool ok = rule == Rule::Full
                          ? mesh_.collapsed_triangles_shape(m.a, m.b, m.target, quality)
                          : mesh_.collapsed_triangles_ok(m.a, m.b, m.target, options_.min_normal_cos, quality);
      if (!ok) continue;
      const double length = (pb - pa).norm();
      // Every term is relative to the diagonal, so that the order of collapses
      // does not change when the mesh is scaled: the area-weighted quadric error
      // is an area times a squared distance (its root: length^2), the shape and
      // the tie-breaking length terms are lengths. The small length term breaks
      // ties in flat regions in favour of short edges (even sizes).
      options[i].priority = std::sqrt(q.error(m.target)) / (diag_ * diag_) +
                            (options_.shape_weight * length * (1.0 - quality) + 1e-3 * length) / diag_;
      if (!any || options[i].priority < out.priority) out = {options[i].priority, m.t, m.a, m.b};
      any = true;
    }
    if (!any) why = Refusal::Flip3D;
    return any;
  }

  // One level (level_passes.h), with the steps below.
  LevelStats run_level(int level, int64_t target, const Progress& progress, int64_t euler) {
    lock_ = level + 1, target_ = target, euler_ = euler;
    return run_level_passes(*this, mesh_, progress, options_.threads);
  }

  // The scheme's steps for run_level_passes.
  using Key = uint64_t;  // an edge (u, v), u < v: u in the high half
  // Every edge once, in order: per vertex u, its neighbours above it, sorted
  // (no sort of the whole edge list). Fixed vertex ranges listed on every
  // core and joined in order: the same list for any thread count.
  void list(std::vector<Key>& edges, const Progress& progress) const {
    constexpr int kChunks = 16;
    // Below this many vertices starting a thread costs more than it saves.
    constexpr int64_t kThreadedListVertices = 65536;
    const int threads = mesh_.num_vertices() < kThreadedListVertices ? 1 : options_.threads;
    std::vector<std::vector<Key>> chunk_edges(kChunks);
    for_chunks(mesh_.num_vertices(), kChunks, threads, progress, "hierarchy",
               [&](int chunk, int64_t begin, int64_t end, const std::function<bool()>& go_on) {
                 std::vector<Key>& out = chunk_edges[chunk];
                 out.reserve(size_t(3 * (end - begin)) + 16);
                 std::vector<int32_t> above;
                 for (int32_t u = int32_t(begin); u < end; ++u) {
                   if ((u & 1023) == 0 && !go_on()) return;
                   above.clear();
                   for (int32_t f : mesh_.vertex_faces(u))
                     for (int32_t w : mesh_.face(f))
                       if (w > u) above.push_back(w);
                   std::sort(above.begin(), above.end());
                   above.erase(std::unique(above.begin(), above.end()), above.end());
                   for (int32_t w : above) out.push_back(uint64_t(uint32_t(u)) << 32 | uint32_t(w));
                 }
               });
    size_t total = 0;
    for (const auto& c : chunk_edges) total += c.size();
    edges.reserve(total);
    for (auto& c : chunk_edges) {
      edges.insert(edges.end(), c.begin(), c.end());
      c = {};
    }
  }
  bool plan(Key edge, Candidate& out, Refusal& why) const {
    return plan(int32_t(edge >> 32), int32_t(edge & 0xffffffffu), out, why);
  }
  void ranked(std::vector<Candidate>&) const {}
  // Deterministic order: priority, then the edge's vertex ids.
  static bool before(const Candidate& x, const Candidate& y) {
    if (x.priority != y.priority) return x.priority < y.priority;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  }
  // A big level runs in parts, on every core (decision 14); what a part
  // could not decide alone, and every edge between parts, follows in
  // priority order on one thread, as a small level does entirely.
  double perform(const std::vector<Candidate>& ranked, LevelStats& stats, const Progress& progress) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<uint32_t> rest;  // indices into ranked, in priority order
    if (parts_allowed(target_)) {
      rest = perform_in_parts(ranked, lock_, stats, progress, euler_);
    } else {
      rest.resize(ranked.size());
      for (size_t i = 0; i < rest.size(); ++i) rest[i] = uint32_t(i);
    }
    const auto in_parts = std::chrono::steady_clock::now();
    for (size_t k = 0; k < rest.size() && mesh_.num_alive_faces() > target_; ++k) {
      progress.poll("hierarchy");
      perform_one(move_of(ranked[rest[k]]), lock_, stats, nullptr, euler_);
    }
    return seconds_between(start, in_parts);
  }

  // The move a ranked edge was planned as, V* exactly as plan() computed it.
  // An edge whose ends are unlocked has the faces and positions around it
  // that it had when ranked, so what plan() checked still holds: all of
  // collapsed_triangles_ok for a half-edge collapse, the shape alone for a
  // full one (Rule::Full: the rule is symmetric, and unlocked ends keep their
  // kinds), whose turn try_collapse checks.
  CollapseMove move_of(const Candidate& c) const {
    const Vec3 &pa = mesh_.position(c.a), &pb = mesh_.position(c.b);
    CollapseMove m{c.a, c.b, c.t, pa + c.t * (pb - pa)};
    m.checked_in_space = rule_of(c.a, c.b) != Rule::Full;
    return m;
  }

  enum class Outcome { Skipped, Collapsed, Refused, Deferred };

  // What a collapse of (a, b) reads: the faces around a and b, their
  // corners' positions and neighbours, and the points in the faces around
  // those corners (an original triangle's image is read in the fan of a
  // vertex all its corners' faces share). Each collapse counts up version_
  // of the closed 1-ring of its V*, which holds every vertex of every face
  // it changed or gave points to; versions only grow, so the same versions
  // of a and b (the same faces) and the same sum over their faces' corners
  // mean nothing read has changed.
  struct Region {
    uint32_t a = 0, b = 0;
    uint64_t corners = 0;
    bool operator==(const Region& o) const { return a == o.a && b == o.b && corners == o.corners; }
  };
  Region region_of(int32_t a, int32_t b) const {
    Region r{version_[a], version_[b], 0};
    for (int32_t end : {a, b})
      for (int32_t f : mesh_.vertex_faces(end))
        for (int32_t w : mesh_.face(f)) r.corners += version_[w];
    return r;
  }
  struct RefusedMove {
    double t = 0;
    Region region;
    Refusal why = Refusal::None;
  };

  // One candidate: skipped when an end is locked (R_e); otherwise the
  // collapse, and a full collapse refused for its V* retried at either end.
  // On success Q(V*) = Q(a) + Q(b) and the closed 1-ring of V* is locked.
  Outcome perform_one(const CollapseMove& m, int32_t lock, LevelStats& stats, PartWork* part, int64_t euler) {
    if (locked_[m.a] == lock || locked_[m.b] == lock) return Outcome::Skipped;
    // A move refused before, with nothing it reads changed since, is refused
    // again without trying it (the cache is kept on one thread: the
    // sequential pass, where the refusals of the last levels are).
    const uint64_t key = uint64_t(uint32_t(m.a)) << 32 | uint32_t(m.b);
    const RefusedMove* before = nullptr;
    if (!part && !refused_.empty()) {
      const auto it = refused_.find(key);
      if (it != refused_.end() && it->second.t == m.t && it->second.region == region_of(m.a, m.b)) before = &it->second;
      if (before && !options_.debug_checks) {
        ++stats.refusals[int(before->why)];
        ++stats.reused_refusals;
        return Outcome::Refused;
      }
    }
    Refusal why = Refusal::None;
    const Outcome out = try_move(m, lock, stats, part, euler, why);
    if (before) {  // debug_checks: the move was tried again, and must be refused as before
      if (out != Outcome::Refused || why != before->why)
        throw std::logic_error("invariant broken: the refusal kept for edge " + std::to_string(m.a) + "-" +
                               std::to_string(m.b) + " is not what trying it again gives");
      ++stats.reused_refusals;
    }
    // A refused move leaves everything as it was: the region is the one it read.
    if (out == Outcome::Refused && !part) refused_[key] = {m.t, region_of(m.a, m.b), why};
    return out;
  }

  // The collapse of m, or a full collapse refused for its V* retried at either end.
  Outcome try_move(const CollapseMove& m, int32_t lock, LevelStats& stats, PartWork* part, int64_t euler,
                   Refusal& why) {
    Refusal r = map_.try_collapse(mesh_, m, options_.min_normal_cos, part);
    if (part && part->deferred) return Outcome::Deferred;
    CollapseMove done = m;
    // A move whose turn fails in space was never a candidate (plan() would have
    // refused it, as it refuses those of chain ends): no retry at its ends.
    const bool never_ranked = r == Refusal::Flip3D && !m.checked_in_space;
    for (int end = 0; r != Refusal::None && r != Refusal::Topology && !never_ranked && m.t > 0 && end < 2; ++end) {
      CollapseMove half = end == 0 ? CollapseMove{m.a, m.b, 0.0, mesh_.position(m.a)}
                                   : CollapseMove{m.b, m.a, 0.0, mesh_.position(m.b)};
      double quality;
      if (!mesh_.collapsed_triangles_ok(half.a, half.b, half.target, options_.min_normal_cos, quality)) continue;
      half.checked_in_space = true;
      const Refusal h = map_.try_collapse(mesh_, half, options_.min_normal_cos, part);
      if (part && part->deferred) return Outcome::Deferred;
      if (h == Refusal::None) {
        r = Refusal::None;
        done = half;
        ++stats.half_collapse_retries;
      }
    }
    if (r != Refusal::None) {
      ++stats.refusals[int(r)];
      why = r;
      return Outcome::Refused;
    }
    ++stats.collapses;
    stats.half_collapses += done.t == 0.0;
    quadrics_[done.a] += quadrics_[done.b];
    if (done.t > 0) {  // a full collapse, of two interior vertices
      const Quadric& q = quadrics_[done.a];
      const double weight = q.a[0] + q.a[3] + q.a[5];  // the planes' weights (unit normals)
      if (weight > 0) {
        stats.interior_error_sum += std::sqrt(std::max(0.0, q.error(done.target)) / weight);
        ++stats.interior_errors;
      }
    }
    // R_e: every edge with an end in the closed 1-ring of V* waits for the next level.
    // Those are the vertices whose faces, neighbours' positions or points changed.
    locked_[done.a] = lock, ++version_[done.a];
    for (int32_t f : mesh_.vertex_faces(done.a))
      for (int32_t w : mesh_.face(f))
        if (w != done.a) locked_[w] = lock, ++version_[w];
    if (options_.debug_checks) check_invariants(mesh_, map_, euler);
    return Outcome::Collapsed;
  }

  // Parts only where they cannot change where the level stops: a level
  // removes at most one face per vertex (a collapse takes two unlocked
  // vertices and removes two faces), so this one cannot reach the target.
  bool parts_allowed(int64_t target) const {
    const int64_t faces = mesh_.num_alive_faces();
    if (faces < kPartsMinFaces) return false;
    int64_t vertices = 0;
    for (int32_t v = 0; v < mesh_.num_vertices(); ++v) vertices += mesh_.vertex_alive(v);
    return faces - vertices > target;
  }

  // The parts: the alive vertices split at the median of the longest side of
  // their box, three times (recursive coordinate bisection), so each part is
  // one region and its border is short. It depends on the mesh alone.
  std::vector<uint8_t> partition() const {
    std::vector<int32_t> ids;
    for (int32_t v = 0; v < mesh_.num_vertices(); ++v)
      if (mesh_.vertex_alive(v)) ids.push_back(v);
    std::vector<uint8_t> part(mesh_.num_vertices(), PartWork::kMixed);
    std::function<void(size_t, size_t, int, uint8_t)> split = [&](size_t lo, size_t hi, int depth, uint8_t id) {
      if (depth == 0 || hi - lo < 2) {
        for (size_t i = lo; i < hi; ++i) part[ids[i]] = id;
        return;
      }
      Vec3 bmin = Vec3::Constant(INFINITY), bmax = Vec3::Constant(-INFINITY);
      for (size_t i = lo; i < hi; ++i) {
        bmin = bmin.cwiseMin(mesh_.position(ids[i]));
        bmax = bmax.cwiseMax(mesh_.position(ids[i]));
      }
      int axis;
      (bmax - bmin).maxCoeff(&axis);
      const size_t mid = lo + (hi - lo) / 2;
      std::nth_element(ids.begin() + lo, ids.begin() + mid, ids.begin() + hi, [&](int32_t x, int32_t y) {
        const double px = mesh_.position(x)[axis], py = mesh_.position(y)[axis];
        return px < py || (px == py && x < y);
      });
      split(lo, mid, depth - 1, uint8_t(2 * id));
      split(mid, hi, depth - 1, uint8_t(2 * id + 1));
    };
    split(0, ids.size(), kPartDepth, 0);
    return part;
  }

  // The parallel phase: each part's candidates (both ends homed in it) in
  // priority order, the parts spread over the threads. A part reads and writes
  // its own faces, vertices and points only, so the outcome does not depend on
  // the number of threads or their timing. Returns the candidates left for
  // the sequential pass: those between parts and those a part deferred.
  std::vector<uint32_t> perform_in_parts(const std::vector<Candidate>& ranked, int32_t lock, LevelStats& stats,
                                         const Progress& progress, int64_t euler) {
    const std::vector<uint8_t> part = partition();
    std::vector<uint8_t> vhome(part), fhome(mesh_.num_face_slots(), PartWork::kMixed);
    for (int32_t f = 0; f < mesh_.num_face_slots(); ++f) {
      if (!mesh_.face_alive(f)) continue;
      const Face& t = mesh_.face(f);
      if (part[t[0]] == part[t[1]] && part[t[1]] == part[t[2]]) {
        fhome[f] = part[t[0]];
      } else {
        for (int32_t w : t) vhome[w] = PartWork::kMixed;
      }
    }
    constexpr int kParts = 1 << kPartDepth;
    std::vector<std::vector<uint32_t>> todo(kParts), deferred(kParts);
    std::vector<uint32_t> rest;
    for (size_t i = 0; i < ranked.size(); ++i) {
      const Candidate& m = ranked[i];
      const uint8_t h = vhome[m.a];
      if (h != PartWork::kMixed && vhome[m.b] == h)
        todo[h].push_back(uint32_t(i));
      else
        rest.push_back(uint32_t(i));
    }
    const int workers = options_.debug_checks ? 1 : std::clamp(options_.threads, 1, kParts);
    map_.begin_parts(workers, vhome, fhome);
    std::vector<LevelStats> part_stats(kParts);
    std::atomic<int> next{0};
    std::atomic<bool> stop{false};
    auto work = [&](int worker) {
      for (int p; !stop.load(std::memory_order_relaxed) && (p = next++) < kParts;) {
        PartWork pw;
        pw.worker = worker, pw.part = uint8_t(p);
        for (uint32_t i : todo[p]) {
          if (stop.load(std::memory_order_relaxed)) return;
          if (worker == 0) progress.poll("hierarchy");
          pw.deferred = false;
          if (perform_one(move_of(ranked[i]), lock, part_stats[p], &pw, euler) == Outcome::Deferred)
            deferred[p].push_back(i);
        }
      }
    };
    run_on_threads(workers, work, stop, progress, "hierarchy");
    map_.end_parts();
    for (int p = 0; p < kParts; ++p) {
      rest.insert(rest.end(), deferred[p].begin(), deferred[p].end());
      stats.collapses += part_stats[p].collapses, stats.half_collapses += part_stats[p].half_collapses;
      stats.part_collapses += part_stats[p].collapses;
      stats.half_collapse_retries += part_stats[p].half_collapse_retries;
      stats.interior_error_sum += part_stats[p].interior_error_sum;
      stats.interior_errors += part_stats[p].interior_errors;
      for (int r = 0; r < int(Refusal::Count); ++r) stats.refusals[r] += part_stats[p].refusals[r];
    }
    std::sort(rest.begin(), rest.end());
    stats.deferred = int64_t(rest.size());
    return rest;
  }

 private:
  static constexpr int kPartDepth = 3;            // 8 parts, whatever the number of threads
  static constexpr int64_t kPartsMinFaces = 8192;  // smaller levels, in priority order alone, give the base its shape
  CollapseMesh& mesh_;
  SurfaceMap& map_;
  std::vector<Quadric>& quadrics_;
  const HierarchyOptions& options_;
  const double diag_;
  std::vector<int32_t> locked_;
  std::vector<uint32_t> version_;  // per vertex (Region)
  std::unordered_map<uint64_t, RefusedMove> refused_;  // the last refusal of each move (a, b), by region
  int32_t lock_ = 0;  // this level's lock (R_e), its target and the Euler characteristic to keep
  int64_t target_ = 0, euler_ = 0;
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
  if (corner_turn_cos < -1.0 || map.constraints().kind(v) != VertexKind::Chain) return false;  // kNoTurnRule
  const auto& chain = map.constraints().neighbours(v);
  const Vec3 in = mesh.position(v) - mesh.position(chain[0]), out = mesh.position(chain[1]) - mesh.position(v);
  const double len = in.norm() * out.norm();
  return len > 0 && in.dot(out) < corner_turn_cos * len;
}

// blobby_3cc, remesh Hausdorff (% of the diagonal) / mean smallest angle at
// 34, 103 and 300 base faces: without the reach 2.00 / 29.3, 0.91 / 39.8,
// 0.55 / 42.5; with a fixed reach 2.82 (1%, the boundary kept until nothing
// else could go) and 0.18 / 39.4 at 300; following the interior (factor 1)
// 1.35 / 25.1, 0.38 / 34.1, 0.18 / 39.4; factor 2 1.29 / 28.5, 0.71 / 36.8,
// 0.18 / 39.7; factor 4 2.42 / 26.4, 0.71 / 36.5, 0.23 / 41.9.
constexpr double kInteriorReach = 2.0;

bool boundary_strays(const CollapseMesh& mesh, const SurfaceMap& map, int32_t v, double reach) {
  if (!(reach < INFINITY) || map.constraints().kind(v) != VertexKind::Chain || !mesh.is_boundary_vertex(v)) return false;
  const auto& chain = map.constraints().neighbours(v);
  const Vec3 a = mesh.position(chain[0]), e = mesh.position(chain[1]) - a, q = mesh.position(v) - a;
  const double l2 = e.squaredNorm();
  const double s = l2 > 0 ? std::clamp(q.dot(e) / l2, 0.0, 1.0) : 0.0;
  return (q - s * e).norm() > reach;
}

Refusal kept_chain_vertex(const CollapseMesh& mesh, const SurfaceMap& map, int32_t v, const HierarchyOptions& options) {
  if (sharp_chain_turn(mesh, map, v, options.corner_turn_cos)) return Refusal::SharpTurn;
  if (boundary_strays(mesh, map, v, options.boundary_reach)) return Refusal::BoundaryReach;
  return Refusal::None;
}

HierarchyResult build_hierarchy(CollapseMesh& mesh, SurfaceMap& map, std::vector<Quadric>& quadrics,
                                const HierarchyOptions& given, double diag, const Progress& progress) {
  HierarchyResult result;
  HierarchyOptions options = given;  // the rules keeping chain vertices may be given up below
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
    // The boundary may stray as far as kInteriorReach times the distance the
    // interior's surface moved in this level's collapses: near a small
    // target the interior is coarse, and boundary vertices kept by a reach
    // below that would only take faces from it.
    if (options.boundary_reach < INFINITY && s.interior_errors > 0)
      options.boundary_reach =
          std::max(options.boundary_reach, kInteriorReach * s.interior_error_sum / double(s.interior_errors));
    progress.report("hierarchy", 1.0 - double(mesh.num_alive_faces() - options.target_faces) /
                                           double(std::max<int64_t>(start_faces - options.target_faces, 1)));
    if (s.collapses + s.removals == 0) {
      // Chain vertices kept for now (sharp turns, boundaries that would
      // stray) are kept while anything else can go; when nothing else can,
      // the target wins over them.
      const bool turns = options.corner_turn_cos >= -1.0 && s.refusals[int(Refusal::SharpTurn)] > 0;
      const bool reach = options.boundary_reach < INFINITY && s.refusals[int(Refusal::BoundaryReach)] > 0;
      if (!turns && !reach) break;
      if (turns) options.corner_turn_cos = HierarchyOptions::kNoTurnRule, result.released_turn_corners = true;
      // The reach doubles each time (a boundary given up at once would go in
      // one rush after the interior, leaving needles): blobby_3cc at 1%.
      if (reach) options.boundary_reach = 2 * options.boundary_reach > diag ? INFINITY : 2 * options.boundary_reach,
                 result.released_boundary_reach = true;
    }
  }
  result.target_reached = mesh.num_alive_faces() <= options.target_faces;
  return result;
}

}  // namespace ecmaps
