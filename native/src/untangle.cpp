// untangle: remesh folds mended in the parameter domain, and the plain remesh
// fitted closer to the original. See untangle.h.
#include "ecmaps/untangle.h"

#include <unsupported/Eigen/BVH>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "ecmaps/base_charts.h"
#include "ecmaps/geometry.h"
#include "ecmaps/loop_smooth.h"
#include "ecmaps/threads.h"

namespace ecmaps {
namespace {

// How far a vertex is tried from where it is, in lattice steps (trials are
// around its current point: a vertex moved before goes on from there).
// Measured at 300 base faces and 3 levels (prototype,
// Blender's judge): steps up to 0.5 mended cow's folds 78 -> 21, up to 1.0
// (a neighbour's lattice point) 78 -> 13; the first stage stops at 0.75,
// short of the neighbours' points, which only the later stages reach.
const std::vector<double> kSteps = {0.15, 0.3, 0.5, 0.75};
// Where those leave folds, the same again with longer moves too. The Loop
// limit's rounds take them from the start: a control vertex moves its own
// limit point by about half its move (Loop's limit mask at valence 6), and
// cow's Loop limit kept 6 folds with the short moves first, 1 with these
// (2026-12-22, 300 base faces, 3 levels).
const std::vector<double> kWideSteps = {0.15, 0.3, 0.5, 0.75, 1.0, 1.25};
constexpr int kMaxRounds = 8;
// The fit (Untangler::fit): a face's error is the larger of its samples'
// distance to the original (kFitSamples: the centroid, the edges' midpoints,
// the points halfway from the centroid to each corner and those a sixth of
// an edge from each corner, where a chord leaving a corner on one flank of a
// crease passes farthest under it) and the distance to it of
// the original vertices it hosts (each original vertex hosted by the remesh
// face nearest it as the widening or the fit begins: an upper bound on its distance to the
// remesh, the direction samples on the remesh miss). The corners of the faces
// whose centroid or hosted vertices lie beyond kFitShare of the largest such
// distance are moved, in up to kFitRounds passes, a move kept when it brings
// its faces' largest error at least kFitGain nearer and leaves no angle
// under the stage's angle (kFitAngles, or under the smallest already there).
// The moves are the mending's short ones (kSteps).
// Measured on 2026-12-25 (session 23, 300 base faces, 3 levels), the
// original's vertices' farthest distance to the remesh (exact), % of the
// diagonal, unfitted / samples only / with the hosted vertices: fandisk
// 0.191 / 0.171 / 0.171, elephant 0.805 / 0.511 / 0.499, knot1 0.232 / 0.233
// / 0.199, cow 1.646 / 1.355 / 1.344, mesh_with_border 0.073 / 0.022 /
// 0.029, blobby_3cc 0.251 / 0.251 / 0.223; hosting the original's face
// centroids too made knot1 worse, and so did a move kept only when neither
// term grows; hosting again each round gained only elephant's 0.497 and took
// 4 times as long on a 1M-face remesh (docs/DESIGN.md decision 16).
// Since session 24 (the same day) 0.6 and 8 rounds, where 0.75 and 4 were:
// knot1's farthest original vertex 0.199 -> 0.169%, elephant's 0.472 ->
// 0.434%, the others' the same (exact); knot1's mean smallest angle 45.5 ->
// 43.5 degrees; 0.5 and 16 rounds gained nothing more (knot1 41.8 degrees).
// Before the hosting, 0.6 and 8 let blobby_3cc's boundary vertex come
// farther, which its host's error now bars.
// Since session 25 (2026-12-25) in stages: every round at 20 degrees, then
// at 15 and at 10 where they still gain (a face that follows a crease is
// thinner than the lattice's), with the six samples near the corners, up to
// 16 rounds a stage. Dense two-way distances (% of the diagonal), before ->
// after: fandisk 0.171 -> 0.118, elephant 0.469 -> 0.447, knot1 0.218 ->
// 0.199, mesh_with_border 0.034 -> 0.023, blobby_3cc 0.223 -> 0.160, cow
// 1.344 as before; faces under 10 degrees the same, under 15 degrees up by
// 12-63 on five meshes of 19,200, mean smallest angles within 0.4 degrees.
// One stage straight at 15 or 12 degrees took elephant 0.469 -> 0.581
// (greedy: the early moves decide); the stages alone (7 samples) gave
// fandisk 0.170 and mesh_with_border 0.025; the barycentric grid of sixths
// (25 samples) kept fewer moves (mesh_with_border 0.032), and edge points
// at quarters instead of sixths fandisk 0.160.
constexpr double kFitShare = 0.6;
constexpr int kFitRounds = 16;
constexpr double kFitGain = 1e-3;
constexpr double kFitAngles[] = {20 * M_PI / 180, 15 * M_PI / 180, 10 * M_PI / 180};
constexpr double kFitSamples[13][3] = {{1 / 3.0, 1 / 3.0, 1 / 3.0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5},
                                       {2 / 3.0, 1 / 6.0, 1 / 6.0}, {1 / 6.0, 2 / 3.0, 1 / 6.0},
                                       {1 / 6.0, 1 / 6.0, 2 / 3.0},
                                       {5 / 6.0, 1 / 6.0, 0}, {1 / 6.0, 5 / 6.0, 0}, {0, 5 / 6.0, 1 / 6.0},
                                       {0, 1 / 6.0, 5 / 6.0}, {1 / 6.0, 0, 5 / 6.0}, {5 / 6.0, 0, 1 / 6.0}};
constexpr int kMaxStages = 4;
// The remesh's thin faces widened on the surface before the mending
// (Untangler::widen_thin_faces): the corners of each face with an angle under
// kWidenAngle move, in up to kWidenRounds passes, to the trial point (the
// mending's long moves, kWideSteps) that raises the smallest angle of their
// faces most, by kWidenGain at least, folding no face and bringing no face's
// error (fit's) past the larger of its own and kWidenShare of the remesh's
// largest. A lattice inherits its base face's shape: a base cap or needle
// (cow's, beside a saddle) makes 64 thin faces at 3 levels; their vertices
// spread within the base face, and those of its edges off them where no
// crease holds them. Measured on 2026-12-25 (session 24, 300 base faces, 3
// levels), faces under 10 degrees: cow 5.17 -> 3.27%, elephant 0.63 ->
// 0.04%, blobby_3cc 0.53 -> 0.01%; under 10 degrees only, cow 3.6%; more
// rounds, 3.2%; without the distance bar elephant's Hausdorff distance
// went 0.50 -> 0.95% (docs/DESIGN.md decision 16).
constexpr double kWidenAngle = 20 * M_PI / 180;
constexpr int kWidenRounds = 4;
constexpr double kWidenGain = 0.5 * M_PI / 180;
constexpr double kWidenShare = 0.5;

using Tree = Eigen::KdBVH<double, 3, int32_t>;

// A triangle mesh's search tree, with each triangle's box (nearest() skips
// a triangle whose box is out of reach). `at` gives a vertex's position.
struct TriangleTree {
  Tree tree;
  std::vector<Eigen::AlignedBox3d> boxes;
  template <class At>
  TriangleTree(const int32_t* faces, int64_t num_faces, At at) : boxes(size_t(num_faces)) {
    std::vector<int32_t> ids(boxes.size());
    for (int32_t t = 0; t < int32_t(ids.size()); ++t) {
      ids[t] = t;
      boxes[t] = Eigen::AlignedBox3d(at(faces[3 * t]));
      boxes[t].extend(at(faces[3 * t + 1])), boxes[t].extend(at(faces[3 * t + 2]));
    }
    tree.init(ids.begin(), ids.end(), boxes.begin(), boxes.end());
  }
};

// Distances this close (relatively) to the closest are ties: a centroid
// over an edge between two triangles is as close to both, and a judge may
// take either (Blender's BVH, in floats, took the other one on elephant).
constexpr double kTie = 1e-6;
inline double tie_of(double best2) { return best2 * (1 + kTie) + 1e-300; }

// The original triangles no farther from `point` than the closest one
// (within kTie), searched within `bound2` (squared): a depth-first walk of
// the tree, the nearer child first, no allocation. Ties are as many as the
// triangles around an original vertex at most; past kMaxTies of them the
// first kMaxTies found decide.
constexpr int kMaxTies = 32;
struct Nearest {
  int32_t faces[kMaxTies];
  double dists[kMaxTies];
  int count = 0;
  double best = INFINITY;
};

// index: mesh's triangles; a triangle whose box is out of reach is not
// measured (most leaves are, once the closest is near).
void nearest(const TriangleTree& index, const MeshView& mesh, const Vec3& point, double bound2, Nearest& out) {
  const Tree& tree = index.tree;
  const std::vector<Eigen::AlignedBox3d>& boxes = index.boxes;
  Tree::Index stack[128];  // 2 per level: KdBVH splits at the median, so under 64 levels
  int top = 0;
  stack[top++] = tree.getRootIndex();
  while (top > 0) {
    const Tree::Index node = stack[--top];
    Tree::VolumeIterator vb = nullptr, ve = nullptr;
    Tree::ObjectIterator ob = nullptr, oe = nullptr;
    tree.getChildren(node, vb, ve, ob, oe);
    for (; ob != oe; ++ob) {
      const int32_t t = *ob;
      if (boxes[t].squaredExteriorDistance(point) > bound2) continue;
      Eigen::Vector3d w;
      const double d = closest_on_triangle(point, mesh.vertex(mesh.faces[3 * t]), mesh.vertex(mesh.faces[3 * t + 1]),
                                           mesh.vertex(mesh.faces[3 * t + 2]), w);
      if (d > bound2) continue;
      if (d < out.best) {  // a new closest: only its ties stay
        out.best = d;
        int kept = 0;
        for (int i = 0; i < out.count; ++i)
          if (out.dists[i] <= tie_of(d)) out.faces[kept] = out.faces[i], out.dists[kept] = out.dists[i], ++kept;
        out.count = kept;
      }
      if (d <= tie_of(out.best) && out.count < kMaxTies)
        out.faces[out.count] = t, out.dists[out.count] = d, ++out.count;
      bound2 = std::min(bound2, out.best * (1 + 2 * kTie) + 1e-300);  // ties stay in reach
    }
    Tree::Index child[2];
    double dist[2];
    int n = 0;
    for (; vb != ve && n < 2; ++vb) {
      const double d = tree.getVolume(*vb).squaredExteriorDistance(point);
      if (d <= bound2) child[n] = *vb, dist[n] = d, ++n;
    }
    if (n == 2 && dist[1] < dist[0]) std::swap(child[0], child[1]);
    for (int i = n - 1; i >= 0; --i) stack[top++] = child[i];  // the nearer one on top, walked first
  }
}

}  // namespace

struct OriginalIndex::Impl {
  explicit Impl(const MeshView& o) : triangles(o.faces, o.num_faces, [&](int32_t v) { return o.vertex(v); }) {}
  TriangleTree triangles;     // the original's
  std::vector<Vec3> normals;  // the original triangles' area normals
};

OriginalIndex::OriginalIndex(const MeshView& o) : impl_(new Impl(o)) {
  impl_->normals.resize(size_t(o.num_faces));
  for (int64_t t = 0; t < o.num_faces; ++t)
    impl_->normals[t] =
        area_normal(o.vertex(o.faces[3 * t]), o.vertex(o.faces[3 * t + 1]), o.vertex(o.faces[3 * t + 2]));
}
OriginalIndex::~OriginalIndex() = default;

namespace {

class Untangler {
 public:
  // Judges the vertices themselves; judge_limit() turns to their Loop limit.
  Untangler(const ForwardMap& m, const InverseMap& inverse, const OriginalIndex& index, int levels,
            std::vector<double>& V, const std::vector<int32_t>& F, std::vector<int32_t>& vf, std::vector<double>& vb,
            std::vector<int32_t>& home, const std::vector<char>& on_crease, const Progress& progress)
      : m_(m), inverse_(inverse), original_tree_(index.impl().triangles), normals_(index.impl().normals),
        step_(1.0 / double(1 << levels)), V_(V), F_(F), vf_(vf), vb_(vb), home_(home), on_crease_(on_crease),
        progress_(progress), J_(&V), JF_(&F) {
    at_ = vertex_faces(F.data(), int64_t(F.size() / 3), int64_t(V.size() / 3));
    judged_at_ = &at_;
    face_stamp_.assign(F.size() / 3, 0);
  }

  // From now on the Loop limit of the vertices is judged (limit_positions:
  // set to the limit of the vertices as they are, and kept up to date).
  // With refinement (limit.levels() > 0) the faces judged are the refined
  // limit's, 4^levels to each remesh face, numbered after it.
  void judge_limit(const LoopLimit& limit, std::vector<double>& limit_positions) {
    limit_ = &limit;
    limit_positions = limit.positions(V_);
    J_ = &limit_positions;
    influence_.clear();  // the vertices' own shares were 1 each
    if (limit.levels() > 0) {
      JF_ = &limit.faces();
      per_ = int64_t(1) << (2 * limit.levels());
      refined_at_ = vertex_faces(JF_->data(), int64_t(JF_->size() / 3), int64_t(limit_positions.size() / 3));
      judged_at_ = &refined_at_;
      face_stamp_.assign(JF_->size() / 3, 0);
    }
  }

  UntangleStats run(bool widen) {
    UntangleStats st;
    const int64_t nf = int64_t(JF_->size() / 3);
    judge_all();
    for (int64_t f = 0; f < nf; ++f) st.folded_before += folded_[f];
    if (widen) st.vertices_widened = widen_thin_faces();
    // Stages: the short moves (not for the limit), then the long ones, again
    // while a stage moves anything (a pair moved opens single moves).
    steps_ = limit_ ? &kWideSteps : &kSteps;
    for (int stage = 0; stage < kMaxStages; ++stage) {
      int64_t left = 0;
      for (int64_t f = 0; f < nf; ++f) left += folded_[f];
      if (left == 0) break;
      int64_t moved = 0;
      bool rings = false;
      for (int round = 0; round < kMaxRounds; ++round) {
        const int64_t now = round_of_moves(rings);
        moved += now;
        if (now == 0) {
          if (rings) break;
          rings = true;  // the folds' own corners are done: their neighbours next
        }
      }
      moved += 2 * pair_moves();
      st.vertices_moved += moved;
      if (moved == 0 && steps_ == &kWideSteps) break;
      steps_ = &kWideSteps;
    }
    if (limit_) {  // the limit of the control points as they end, not as the moves summed it
      *J_ = limit_->positions(V_);
      judge_all();
    }
    for (int64_t f = 0; f < nf; ++f) st.folded_after += folded_[f];
    return st;
  }

 private:
  // A move kept: the faces it changed, judged again and stamped.
  void changed(const std::vector<int32_t>& region) {
    ++epoch_;
    for (int32_t f : region) folded_[f] = folded(f, &far_[f]), changed_at_[f] = epoch_;
  }

  // Each chunk writes its own faces' flags: the same for any thread count.
  void judge_all() {
    changed_at_.assign(JF_->size() / 3, 0);
    epoch_ = 0;
    tried_.clear();
    folded_.assign(JF_->size() / 3, 0);
    far_.assign(JF_->size() / 3, 0.0);
    for_chunks(int64_t(folded_.size()), 16, inverse_.threads(), progress_, kStage,
               [&](int, int64_t begin, int64_t end, const std::function<bool()>& go_on) {
                 for (int64_t f = begin; f < end; ++f) {
                   if ((f & 255) == 0 && !go_on()) return;
                   folded_[f] = folded(f, &far_[f]);
                 }
               });
  }

  // What is judged: the vertex, or its limit point.
  Vec3 position(int32_t v) const { return Vec3((*J_)[3 * v], (*J_)[3 * v + 1], (*J_)[3 * v + 2]); }

  // The judged points that moving vertex v moves, with their shares of its move.
  const std::vector<std::pair<int32_t, double>>& moved_by(int32_t v) {
    auto it = influence_.find(v);
    if (it == influence_.end())
      it = influence_.emplace(v, limit_ ? limit_->influence(v) : std::vector<std::pair<int32_t, double>>{{v, 1.0}})
               .first;
    return it->second;
  }

  // The faces whose judged corners moving v (and w, if given) moves, once
  // each: v's in order, then those of w's that v does not move.
  const std::vector<int32_t>& faces_moved_by(int32_t v, int32_t w = -1) {
    ++stamp_now_;
    region_.clear();
    for (int32_t x : {v, w})
      if (x >= 0) add_faces_moved_by(x);
    return region_;
  }
  void add_faces_moved_by(int32_t v) {
    for (const auto& [u, w] : moved_by(v))
      for (int64_t i = judged_at_->begin(u); i < judged_at_->end(u); ++i) {
        const int32_t f = judged_at_->around[i];
        if (face_stamp_[f] != stamp_now_) face_stamp_[f] = stamp_now_, region_.push_back(f);
      }
  }

  // Folded: its normal against the closest original triangle's, or no area.
  // distance2: where given, the centroid's squared distance to the
  // original (0 where it is not measured).
  bool folded(int64_t f, double* distance2 = nullptr) const {
    if (distance2) *distance2 = 0;
    const std::vector<int32_t>& JF = *JF_;
    const Vec3 a = position(JF[3 * f]), b = position(JF[3 * f + 1]), c = position(JF[3 * f + 2]);
    const Vec3 n = area_normal(a, b, c);
    if (!(n.squaredNorm() > 0)) return true;
    const Vec3 centre = (a + b + c) / 3.0;
    // The original triangles of the remesh face's corners (the face judged,
    // or the one it refines) bound the distance to the closest one (the
    // search then opens only the boxes that near).
    double bound2 = INFINITY;
    const int64_t g = f / per_;
    for (int k = 0; k < 3; ++k)
      if (home_[F_[3 * g + k]] >= 0) bound2 = std::min(bound2, distance2_to(home_[F_[3 * g + k]], centre));
    if (!(bound2 < INFINITY)) return false;  // no corner on the surface: nothing to judge by
    Nearest q;
    nearest(original_tree_, m_.original, centre, bound2 * (1 + 1e-9) + 1e-300, q);
    if (q.count == 0) return true;
    if (distance2) *distance2 = q.best;
    for (int i = 0; i < q.count; ++i)  // any tie against it folds it
      if (!(n.dot(normals_[q.faces[i]]) > 0)) return true;
    return false;
  }

  double distance2_to(int32_t t, const Vec3& p) const {
    const MeshView& o = m_.original;
    Eigen::Vector3d w;
    return closest_on_triangle(p, o.vertex(o.faces[3 * t]), o.vertex(o.faces[3 * t + 1]), o.vertex(o.faces[3 * t + 2]), w);
  }

  // The folded faces of a region as it is now; -1 if one of them was not
  // folded before the move (a move may only mend); past `most` folded (a
  // move no better than the best found), most + 1 at once. The region lists
  // its folded faces first (by_folds_first), so that bound ends the count
  // early: most trials of a fold leave it folded.
  int folds_in(const std::vector<int32_t>& region, int most) const {
    int k = 0;
    for (int32_t f : region) {
      if (!folded(f)) continue;
      if (!folded_[f]) return -1;
      if (++k > most) return k;
    }
    return k;
  }
  // The most folds a trial may leave and still be kept or tie the best
  // (ties matter once the best mends something).
  static int most_kept(int best, int now) { return best < now ? best : now - 1; }
  void by_folds_first(std::vector<int32_t>& region) const {
    std::stable_partition(region.begin(), region.end(), [&](int32_t f) { return folded_[f] != 0; });
  }

  // The smallest angle of the region's faces (or the first one under `stop`).
  double smallest_angle_in(const std::vector<int32_t>& region, double stop = -1) const {
    double worst = M_PI;
    for (int32_t f : region)
      if ((worst = std::min(worst, smallest_angle_of(f))) < stop) break;
    return worst;
  }
  // The angle opposite the shortest edge (one atan2, not three: the
  // widening ranks every trial by it).
  double smallest_angle_of(int32_t f) const {
    const int32_t* t = &(*JF_)[3 * size_t(f)];
    const Vec3 p[3] = {position(t[0]), position(t[1]), position(t[2])};
    int k = 0;  // the corner opposite the shortest edge
    double shortest = INFINITY;
    for (int i = 0; i < 3; ++i) {
      const double l = (p[(i + 2) % 3] - p[(i + 1) % 3]).squaredNorm();
      if (l < shortest) shortest = l, k = i;
    }
    const Vec3 u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
    return std::atan2(u.cross(w).norm(), u.dot(w));
  }

  // The corners of the faces with an angle under kWidenAngle, each moved
  // to the trial point that raises the smallest angle of its faces most
  // (kWidenAngle's comment). The trials are ranked by their angle, and the
  // best that folds no face and keeps its faces' error under the bar is
  // kept, so that the searches run for few of them. A corner of a folded
  // face is left to the mending. Returns the moves kept.
  int64_t widen_thin_faces() {
    int64_t kept = 0;
    steps_ = &kWideSteps;
    const int64_t nf = int64_t(F_.size() / 3);
    // The faces to look at: all of them, then those the last round's moves changed.
    std::vector<int32_t> look(static_cast<size_t>(nf));
    for (int32_t f = 0; f < int32_t(nf); ++f) look[size_t(f)] = f;
    for (int round = 0; round < kWidenRounds; ++round) {
      std::vector<char> chosen(V_.size() / 3, 0);
      bool any = false;
      for (int32_t f : look)
        if (smallest_angle_of(f) < kWidenAngle)
          for (int k = 0; k < 3; ++k) chosen[F_[3 * size_t(f) + k]] = 1, any = true;
      if (!any) break;
      look.clear();
      if (hosted_.start.empty()) host_original_vertices();
      // A move's faces may come up to a share of the remesh's largest error
      // (or stay under their own): the Hausdorff distance stays where it was.
      double worst2 = 0;
      for (int64_t f = 0; f < nf; ++f) worst2 = std::max({worst2, far_[f], hosted_far_[f]});
      int64_t moved = 0;
      for (int32_t v = 0; v < int32_t(chosen.size()); ++v) {
        if (!chosen[v]) continue;
        progress_.poll(kStage);
        const std::vector<Trial> ts = trials(v);
        if (ts.empty()) continue;
        std::vector<int32_t> region = faces_moved_by(v);
        int now = 0;
        for (int32_t f : region) now += folded_[f];
        if (now > 0) continue;  // the mending's: a fold's corners moved here were harder to mend after
        // Its own faces (the judged faces at its own point), the thinnest
        // first: a trial that leaves one under the bar is refused at the
        // first face. The rest of the region may not get thinner than it
        // was: with a fitted Loop limit a move reaches two rings out, where
        // a thin face it hardly moves would hold the region's least angle.
        std::vector<int32_t> at_v(judged_at_->around.begin() + judged_at_->begin(v),
                                  judged_at_->around.begin() + judged_at_->end(v));
        const double before = sort_by(at_v, [&](int32_t f) { return smallest_angle_of(f); });
        const double least = sort_by(region, [&](int32_t f) { return smallest_angle_of(f); });
        const Change was = change_of(v);
        const std::vector<Vec3> judged = judged_of(v);
        std::vector<std::pair<double, Change>> ranked;  // (-smallest angle of its own faces, trial)
        for (const Trial& t : ts) {
          const Change c = change_to(t);
          if (c.home < 0) continue;
          place(v, c, was, judged);
          const double angle = smallest_angle_in(at_v, before + kWidenGain);
          if (angle >= before + kWidenGain && smallest_angle_in(region, least) >= least) ranked.push_back({-angle, c});
        }
        place(v, was, was, judged);
        if (ranked.empty()) continue;
        std::stable_sort(ranked.begin(), ranked.end(),
                         [](const auto& x, const auto& y) { return x.first < y.first; });
        // The region's own error, found only when a trial comes past the share.
        double allowed2 = kWidenShare * kWidenShare * worst2;
        bool own = false;
        Change best = was;
        for (const auto& [unused, c] : ranked) {
          place(v, c, was, judged);
          if (folds_in(region, 0) != 0) continue;
          if (!within2(region, allowed2) && !own) {
            own = true;
            place(v, was, was, judged);
            for (int32_t f : region) allowed2 = std::max({allowed2, sample_error2(f, INFINITY), hosted2(f)});
            place(v, c, was, judged);
          }
          if (!within2(region, allowed2)) continue;
          best = c;
          break;
        }
        if (keep(v, best, was, judged, region)) {
          ++moved;
          look.insert(look.end(), region.begin(), region.end());
        }
      }
      kept += moved;
      if (moved == 0) break;
      std::sort(look.begin(), look.end());
      look.erase(std::unique(look.begin(), look.end()), look.end());
    }
    return kept;
  }
  // Sorts the region by key(f), smallest first; returns the smallest key.
  template <class Key>
  static double sort_by(std::vector<int32_t>& region, Key key) {
    std::vector<std::pair<double, int32_t>> keyed;
    for (int32_t f : region) keyed.push_back({key(f), f});
    std::sort(keyed.begin(), keyed.end());
    for (size_t i = 0; i < region.size(); ++i) region[i] = keyed[i].second;
    return keyed.front().first;
  }
  // Where the judged points moving v moves are now (what place() restores).
  std::vector<Vec3> judged_of(int32_t v) {
    std::vector<Vec3> judged;
    for (const auto& [u, share] : moved_by(v)) judged.push_back(position(u));
    return judged;
  }
 public:
  // The remesh brought closer to the original where the two are farthest
  // apart (#15 item 4): the corners of the faces whose centroid or hosted
  // vertices lie farthest (kFitShare's comment) are moved, each to the trial
  // point that brings its faces' largest error lowest, when that gains,
  // newly folds no face and leaves no angle under min(its faces' smallest,
  // the stage's angle): all the rounds at 20 degrees first, then lower
  // (kFitAngles). A face across a crease
  // or a sharp bend of the original cuts it as a chord; a corner moved onto
  // the crease makes two faces that follow it. Base vertices stay, and
  // crease points slide along their base edge, as in the mending. Returns
  // the moves kept.
  int64_t fit() {
    if (limit_) throw std::logic_error("untangle: the fit is for remeshes on the surface, not a limit");
    if (hosted_.start.empty()) host_original_vertices();  // or hosted as widen_thin_faces began
    int64_t kept = 0;
    steps_ = &kSteps;
    for (const double stage_angle : kFitAngles) {
      for (int round = 0; round < kFitRounds; ++round) {
        // Each face's error: its centroid's distance, or a hosted original
        // vertex's, whichever is larger.
        std::vector<double> error(far_.size());
        double worst2 = 0;
        for (size_t f = 0; f < far_.size(); ++f)
          worst2 = std::max(worst2, error[f] = std::max(far_[f], hosted_far_[f]));
        const double reach2 = kFitShare * kFitShare * worst2;
        std::vector<std::pair<double, int32_t>> chosen;  // (-farthest face, vertex): the farthest first
        std::vector<double> farthest(V_.size() / 3, -1.0);
        for (size_t f = 0; f < far_.size(); ++f)
          if (error[f] > reach2)
            for (int k = 0; k < 3; ++k) farthest[F_[3 * f + k]] = std::max(farthest[F_[3 * f + k]], error[f]);
        for (int32_t v = 0; v < int32_t(farthest.size()); ++v)
          if (farthest[v] >= 0) chosen.push_back({-farthest[v], v});
        std::sort(chosen.begin(), chosen.end());
        int64_t moved = 0;
        for (const auto& [unused, v] : chosen) {
          progress_.poll(kStage);
          std::vector<Trial> ts = trials(v);
          if (ts.empty()) continue;
          std::vector<int32_t> region = faces_moved_by(v);
          // Its faces, the farthest first: a trial ends at the first face no
          // nearer than the best.
          const double before2 =
              -sort_by(region, [&](int32_t f) { return -std::max(sample_error2(f, INFINITY), hosted2(f)); });
          int now = 0;
          for (int32_t f : region) now += folded_[f];
          const double floor = std::min(smallest_angle_in(region), stage_angle);
          const Change was = change_of(v);
          const std::vector<Vec3> judged = judged_of(v);
          double best2 = before2 * (1 - kFitGain) * (1 - kFitGain);
          Change best_c = was;
          for (const Trial& t : ts) {
            const Change c = change_to(t);
            if (c.home < 0) continue;
            place(v, c, was, judged);
            if (smallest_angle_in(region) < floor) continue;
            double e2 = 0;
            for (int32_t f : region)  // the hosted vertices first: they need no search
              if ((e2 = std::max(e2, hosted2(f))) >= best2 || (e2 = std::max(e2, sample_error2(f, best2))) >= best2)
                break;
            if (e2 >= best2) continue;
            const int k = folds_in(region, now);
            if (k < 0 || k > now) continue;
            best2 = e2, best_c = c;
          }
          moved += keep(v, best_c, was, judged, region);  // the best, or back exactly as it was
        }
        kept += moved;
        if (moved == 0) break;
      }
    }
    return kept;
  }

  // The faces judged that are folded now.
  int64_t folds_left() const {
    int64_t n = 0;
    for (char x : folded_) n += x;
    return n;
  }

 private:
  // The largest squared distance from face f's sample points to the
  // original, or the first one past `stop2`.
  double sample_error2(int32_t f, double stop2) const {
    const int32_t* t = &F_[3 * size_t(f)];
    const Vec3 a = position(t[0]), b = position(t[1]), c = position(t[2]);
    double worst = 0;
    for (const auto& w : kFitSamples) {
      worst = std::max(worst, sample_distance2(w[0] * a + w[1] * b + w[2] * c, t, 0));
      if (worst >= stop2) return worst;
    }
    return worst;
  }
  // The squared distance from point x of remesh face t to the original. Its
  // corners' original triangles bound it and the search; where they come
  // within `enough2`, that bound is returned without the search.
  double sample_distance2(const Vec3& x, const int32_t* t, double enough2) const {
    double bound2 = INFINITY;
    for (int k = 0; k < 3; ++k)
      if (home_[t[k]] >= 0) bound2 = std::min(bound2, distance2_to(home_[t[k]], x));
    if (bound2 <= enough2) return bound2;
    Nearest q;
    nearest(original_tree_, m_.original, x, bound2 * (1 + 1e-9) + 1e-300, q);
    return q.count > 0 ? q.best : 0;
  }

  // Whether every face of the region has its samples and hosted vertices
  // within sqrt(bound2) of the original and of it (the search runs only
  // where the corners' original triangles do not settle it).
  bool within2(const std::vector<int32_t>& region, double bound2) const {
    for (int32_t f : region) {
      if (hosted2(f) > bound2) return false;
      const int32_t* t = &F_[3 * size_t(f)];
      const Vec3 a = position(t[0]), b = position(t[1]), c = position(t[2]);
      for (const auto& w : kFitSamples)
        if (sample_distance2(w[0] * a + w[1] * b + w[2] * c, t, bound2) > bound2) return false;
    }
    return true;
  }

  // The original's vertices, each hosted by the remesh face closest to it
  // as the fit begins: that face's distance bounds the vertex's distance
  // to the remesh from above however the fit moves it
  // (and any other face), so a fit that lowers the bound brings the original
  // nearer the remesh, the direction of the Hausdorff distance the samples on
  // the remesh do not see (an original ridge or boundary between remesh
  // vertices). Unreferenced vertices are not hosted.
  void host_original_vertices() {
    const MeshView& o = m_.original;
    const int64_t nf = int64_t(F_.size() / 3);
    // The judged points (the limit's, once judged), for the tree's boxes and the distances alike
    // (the distances were the surface points' while the boxes were the limit's).
    const MeshView remesh{J_->data(), int64_t(J_->size() / 3), F_.data(), nf};
    const TriangleTree index(F_.data(), nf, [&](int32_t v) { return position(v); });
    const bool lattice = nf == m_.base.num_faces * lattice_n() * lattice_n();
    std::vector<int32_t> host(size_t(o.num_vertices), -1);
    for_chunks(o.num_vertices, 16, inverse_.threads(), progress_, kStage,
               [&](int, int64_t begin, int64_t end, const std::function<bool()>& go_on) {
                 for (int64_t v = begin; v < end; ++v) {
                   if ((v & 255) == 0 && !go_on()) return;
                   // An unreferenced vertex (which may be anywhere, or NaN) is not the surface's.
                   if (m_.vertex_face[v] < 0 || !o.vertex(v).allFinite()) continue;
                   // The lattice face over its parameter point bounds the search (any face
                   // would do: the nearest is found all the same, only sooner).
                   double bound2 = INFINITY;
                   if (lattice) {
                     const int32_t f = lattice_face(v);
                     Eigen::Vector3d w;
                     bound2 = closest_on_triangle(o.vertex(v), position(F_[3 * f]), position(F_[3 * f + 1]),
                                                  position(F_[3 * f + 2]), w) * (1 + 2 * kTie) + 1e-300;
                     if (!(bound2 <= INFINITY)) bound2 = INFINITY;  // a face not placed (NaN) bounds nothing
                   }
                   Nearest q;
                   nearest(index, remesh, o.vertex(v), bound2, q);
                   if (q.count > 0) host[v] = *std::min_element(q.faces, q.faces + q.count);  // ties: the first face
                 }
               });
    hosted_ = group_by(host.data(), int64_t(host.size()), nf);
    hosted_far_.resize(size_t(nf));
    for (int32_t f = 0; f < int32_t(nf); ++f) hosted_far_[f] = hosted2(f);
  }

  // The remesh's lattice: n steps along each base edge, and its faces as
  // remesh() numbers them, n^2 to each base face, row by row (j), each row
  // the up triangle at i, then the down one.
  int64_t lattice_n() const { return std::llround(1 / step_); }
  int32_t lattice_face(int64_t v) const {
    const int64_t n = lattice_n();
    const double x = m_.vertex_bary[3 * v + 1] * double(n), y = m_.vertex_bary[3 * v + 2] * double(n);
    const int64_t j = std::clamp<int64_t>(int64_t(std::floor(y)), 0, n - 1);
    const int64_t i = std::clamp<int64_t>(int64_t(std::floor(x)), 0, n - 1 - j);
    const bool up = i + j == n - 1 || (x - double(i)) + (y - double(j)) <= 1;
    return int32_t(m_.vertex_face[v] * n * n + j * (2 * n - j) + 2 * i + (up ? 0 : 1));
  }

  // The largest squared distance from face f to the original vertices it hosts.
  double hosted2(int32_t f) const {
    const int32_t* t = &F_[3 * size_t(f)];
    const Vec3 a = position(t[0]), b = position(t[1]), c = position(t[2]);
    double worst = 0;
    for (int64_t i = hosted_.begin(f); i < hosted_.end(f); ++i) {
      Eigen::Vector3d w;
      worst = std::max(worst, closest_on_triangle(m_.original.vertex(hosted_.around[size_t(i)]), a, b, c, w));
    }
    return worst;
  }

  // A parameter point: base face and barycentrics.
  struct Trial {
    int32_t face;
    Eigen::Vector3d w;
  };

  // The parameter points v is tried at: along lattice directions e_i - e_j
  // and their bisectors, inside v's base face; a point of a base edge also
  // along the edge, and, unless the edge carries a crease (a feature or the
  // boundary, which the remesh must follow), into the faces on either side.
  // Base vertices stay.
  std::vector<Trial> trials(int32_t v) const {
    const Eigen::Vector3d w(vb_[3 * v], vb_[3 * v + 1], vb_[3 * v + 2]);
    int inside = 0;
    for (int k = 0; k < 3; ++k) inside += w[k] > 0;
    std::vector<Trial> out;
    if (inside == 3) {
      inner_trials(vf_[v], w, out);
    } else if (inside == 2) {
      const int zero = w[0] == 0 ? 0 : w[1] == 0 ? 1 : 2, i = (zero + 1) % 3, j = (zero + 2) % 3;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[i] = 1, d[j] = -1;
      for (double s : *steps_)
        for (const Eigen::Vector3d& x : {Eigen::Vector3d(w + s * step_ * d), Eigen::Vector3d(w - s * step_ * d)})
          if (x[i] > 0 && x[j] > 0) out.push_back({vf_[v], x});
      if (on_crease_[v]) return out;
      const BaseCharts& base = inverse_.base_charts();
      const Face& t = base.face(vf_[v]);
      const int32_t g = base.across(vf_[v], t[i], t[j]);
      if (g < 0) return out;  // a boundary edge, not marked as a crease
      inner_trials(vf_[v], w, out);
      const Face& u = base.face(g);
      Eigen::Vector3d wg = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) wg[k] = u[k] == t[i] ? w[i] : u[k] == t[j] ? w[j] : 0.0;
      inner_trials(g, wg, out);
    }
    return out;
  }

  // Points inside face f around w (which may lie on its edge).
  void inner_trials(int32_t f, const Eigen::Vector3d& w, std::vector<Trial>& out) const {
    Eigen::Vector3d dirs[12];
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[i] = 1, d[j] = -1;
      // Towards corner i and away from it, between the lattice directions:
      // e_i - (e_j + e_k) / 2, as long as they are.
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[i] = 1, e[j] = -0.5, e[k] = -0.5;
      e /= std::sqrt(0.75);
      dirs[4 * i] = d, dirs[4 * i + 1] = -d, dirs[4 * i + 2] = e, dirs[4 * i + 3] = -e;
    }
    for (double s : *steps_)
      for (const Eigen::Vector3d& d : dirs) {
        const Eigen::Vector3d x = w + s * step_ * d;
        if (x[0] > 0 && x[1] > 0 && x[2] > 0) out.push_back({f, x});
      }
  }

  // One pass over the vertices of folded faces (with `rings`, also over
  // their neighbours), in vertex order; returns the moves kept.
  int64_t round_of_moves(bool rings) {
    std::vector<char> chosen(V_.size() / 3, 0);
    for (size_t f = 0; f < folded_.size(); ++f) {
      if (!folded_[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const int32_t v = F_[3 * (f / per_) + k];
        chosen[v] = 1;
        if (!rings) continue;
        for (int64_t i = at_.begin(v); i < at_.end(v); ++i)
          for (int c = 0; c < 3; ++c) chosen[F_[3 * size_t(at_.around[i]) + c]] = 1;
      }
    }
    int64_t moved = 0;
    for (int32_t v = 0; v < int32_t(chosen.size()); ++v) {
      if (!chosen[v]) continue;
      progress_.poll(kStage);
      std::vector<int32_t> region = faces_moved_by(v);
      by_folds_first(region);
      int now = 0;
      for (int32_t f : region) now += folded_[f];
      if (now == 0) continue;
      // What a move changes, as it was: the vertex, and the points judged.
      const Change was = change_of(v);
      std::vector<Vec3> judged;
      for (const auto& [u, share] : moved_by(v)) judged.push_back(position(u));
      int best = now;
      double best_angle = -1;
      Change best_c = was;
      for (const Trial& t : trials(v)) {
        const Change c = change_to(t);
        if (c.home < 0) continue;
        place(v, c, was, judged);
        const int k = folds_in(region, most_kept(best, now));
        if (k < 0) continue;
        if (k < best || (k == best && k < now && smallest_angle_in(region) > best_angle))
          best = k, best_angle = smallest_angle_in(region), best_c = c;
      }
      place(v, best_c, was, judged);  // the best, or back exactly as it was
      if (best < now) {
        ++moved;
        changed(region);
      }
    }
    return moved;
  }

  // Two corners of a folded face moved together, each to one of its trial
  // points: what one move alone cannot mend (a face along a base edge, with
  // two of its corners on it). Kept under the same rule as a single move.
  // Returns the pairs moved.
  int64_t pair_moves() {
    int64_t moved = 0;
    auto any_folded = [&](size_t f) {  // remesh face f, or a refined face of it
      for (int64_t g = int64_t(f) * per_; g < int64_t(f + 1) * per_; ++g)
        if (folded_[g]) return true;
      return false;
    };
    for (size_t f = 0; f < F_.size() / 3; ++f) {
      for (int k = 0; k < 3 && any_folded(f); ++k) {
        const int32_t a = F_[3 * f + k], b = F_[3 * f + (k + 1) % 3];
        progress_.tick(kStage);  // a pair tries thousands of points
        const std::vector<Trial> ta = trials(a), tb = trials(b);
        if (ta.empty() || tb.empty()) continue;
        std::vector<int32_t> region = faces_moved_by(a, b);
        // Tried before with these moves, and nothing in its region changed
        // since: it would find nothing again (the stages repeat the pairs).
        // What a pair reads changes only by kept moves, each of which stamps
        // every face with a corner it moves: the moved vertices' parameter
        // points, homes and positions, the judged points, the fold flags
        // (with refinement, a control vertex moves a corner of every refined
        // face of its remesh faces: Loop's weights are positive).
        const auto key = std::make_tuple(a, b, steps_);
        const auto tried = tried_.find(key);
        int64_t last_change = 0;
        for (int32_t g : region) last_change = std::max(last_change, changed_at_[g]);
        if (tried != tried_.end() && tried->second >= last_change) continue;
        by_folds_first(region);
        int now = 0;
        for (int32_t g : region) now += folded_[g];
        // Both as they were, and every point judged that either moves.
        const Change was_a = change_of(a), was_b = change_of(b);
        const Shares shares = shares_of(a, b);
        const std::vector<int32_t>& points = shares.points;
        std::vector<Vec3> judged;
        for (int32_t u : points) judged.push_back(position(u));
        if (limit_) nearest_moves_first(region, now, points, shares);
        // Surface points of both's trials, found once.
        std::vector<Change> at_a, at_b;
        for (const Trial& t : ta) at_a.push_back(change_to(t));
        for (const Trial& t : tb) at_b.push_back(change_to(t));
        // The region's faces by what they read: a's move alone, b's alone,
        // both, or neither (their flags stand). A face of one is judged once
        // per trial of that one, not once per pair of trials: of a's trials
        // many fold a face that b never moves, and every pair with them is
        // refused at once. The pairs judge the faces of both.
        const Split split = split_of(region, a, b, shares);
        const std::vector<int> alone_a = folds_alone(split.of_a, a, at_a, was_a, b, was_b, true, points, judged, shares);
        const std::vector<int> alone_b = folds_alone(split.of_b, b, at_b, was_b, a, was_a, false, points, judged, shares);
        int best = now;
        double best_angle = -1;
        Change best_a = was_a, best_b = was_b;
        for (size_t i = 0; i < at_a.size(); ++i) {
          progress_.poll(kStage);  // a pair tries up to ~100 x 100 points
          const Change& ca = at_a[i];
          if (ca.home < 0 || alone_a[i] < 0) continue;
          for (size_t j = 0; j < at_b.size(); ++j) {
            const Change& cb = at_b[j];
            if (cb.home < 0 || alone_b[j] < 0) continue;
            // Counted as folds_in(region, most) counts: -1 for a face newly
            // folded, past `most` no better than the best.
            const int most = most_kept(best, now), known = split.folded_standing + alone_a[i] + alone_b[j];
            if (known > most) continue;
            place_both(a, ca, was_a, b, cb, was_b, points, judged, shares);
            const int in_both = folds_in(split.of_both, most - known);
            if (in_both < 0) continue;
            const int kk = known + in_both;
            if (kk < best || (kk == best && kk < now && smallest_angle_in(region) > best_angle))
              best = kk, best_angle = smallest_angle_in(region), best_a = ca, best_b = cb;
          }
        }
        place_both(a, best_a, was_a, b, best_b, was_b, points, judged, shares);  // the best, or back as they were
        if (best < now) {
          ++moved;
          changed(region);
        } else {
          tried_[key] = epoch_;
        }
      }
    }
    return moved;
  }

  // A vertex where it is or may go: its point in space, its parameter point
  // (base face, barycentrics) and the original triangle it lies in.
  struct Change {
    Vec3 p;
    int32_t face;
    Eigen::Vector3d w;
    int32_t home;
  };
  Change change_of(int32_t v) const {
    return {Vec3(V_[3 * v], V_[3 * v + 1], V_[3 * v + 2]), vf_[v],
            Eigen::Vector3d(vb_[3 * v], vb_[3 * v + 1], vb_[3 * v + 2]), home_[v]};
  }
  // v placed at `best`, or back exactly as it was; a move (of the widening
  // or the fit) judges its faces again, with their hosted vertices' error.
  // Returns whether v moved.
  bool keep(int32_t v, const Change& best, const Change& was, const std::vector<Vec3>& judged,
            const std::vector<int32_t>& region) {
    place(v, best, was, judged);
    if (best.face == was.face && best.w == was.w) return false;
    changed(region);
    for (int32_t f : region) hosted_far_[f] = hosted2(f);
    return true;
  }

  // Trial point t on the surface (home -1: the inverse map has no answer).
  Change change_to(const Trial& t) const {
    const SurfacePoint at = inverse_.locate(t.face, t.w);
    return {at.face < 0 ? Vec3::Zero() : at.position(m_.original), t.face, t.w, at.face};
  }
  void set(int32_t v, const Change& c) {
    for (int k = 0; k < 3; ++k) V_[3 * v + k] = c.p[k], vb_[3 * v + k] = c.w[k];
    vf_[v] = c.face, home_[v] = c.home;
  }

  // The points judged that a or b moves (a's in order, then b's others),
  // and each one's shares of a's and of b's moves (0 where it has none),
  // found once per pair: a pair tries thousands of placements.
  struct Shares {
    std::vector<int32_t> points;
    std::vector<double> a, b;
    std::unordered_map<int32_t, size_t> at;  // each point's place in `points`
  };
  Shares shares_of(int32_t a, int32_t b) {
    Shares out;
    for (auto [v, to] : {std::pair{a, &out.a}, std::pair{b, &out.b}})
      for (const auto& [u, share] : moved_by(v)) {
        const auto [it, added] = out.at.emplace(u, out.points.size());
        if (added) out.points.push_back(u), out.a.push_back(0.0), out.b.push_back(0.0);
        (*to)[it->second] = share;
      }
    return out;
  }

  // A pair's region reordered: the few faces not folded whose corners move
  // most, then the folded ones, then the rest, those moving most first. A
  // trial is refused at the first face it folds, most likely among those
  // that move most, or once it leaves as many folds as the best (with
  // refinement a region holds hundreds of faces, several folded). Whether a
  // trial folds a face, and how many it leaves, does not depend on the
  // order, so neither does any result.
  void nearest_moves_first(std::vector<int32_t>& region, int folds, const std::vector<int32_t>& points,
                           const Shares& shares) const {
    constexpr size_t kFirst = 8;
    std::unordered_map<int32_t, double> most;
    for (size_t i = 0; i < points.size(); ++i) most[points[i]] = std::abs(shares.a[i]) + std::abs(shares.b[i]);
    auto weight = [&](int32_t f) {
      double w = 0;
      for (int k = 0; k < 3; ++k) {
        auto it = most.find((*JF_)[3 * size_t(f) + k]);
        if (it != most.end()) w = std::max(w, it->second);
      }
      return w;
    };
    std::vector<std::pair<double, int32_t>> rest;
    for (auto it = region.begin() + folds; it != region.end(); ++it) rest.push_back({-weight(*it), *it});
    std::stable_sort(rest.begin(), rest.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    const size_t first = std::min(kFirst, rest.size());
    std::vector<int32_t> out;
    out.reserve(region.size());
    for (size_t i = 0; i < first; ++i) out.push_back(rest[i].second);
    out.insert(out.end(), region.begin(), region.begin() + folds);
    for (size_t i = first; i < rest.size(); ++i) out.push_back(rest[i].second);
    region = std::move(out);
  }

  // A pair's region split by the moves each face reads: its judged corners'
  // shares of a's and of b's moves, and the parameter points of its remesh
  // face's corners (folded() bounds its search by their homes).
  struct Split {
    std::vector<int32_t> of_a, of_b, of_both;  // in the region's order
    int folded_standing = 0;                   // folded faces that read neither
  };
  Split split_of(const std::vector<int32_t>& region, int32_t a, int32_t b, const Shares& shares) const {
    Split out;
    for (int32_t f : region) {
      bool reads_a = false, reads_b = false;
      for (int k = 0; k < 3; ++k) {
        const int32_t corner = F_[3 * size_t(f / per_) + k];
        reads_a |= corner == a, reads_b |= corner == b;
        const auto it = shares.at.find((*JF_)[3 * size_t(f) + k]);
        if (it == shares.at.end()) continue;
        reads_a |= shares.a[it->second] != 0, reads_b |= shares.b[it->second] != 0;
      }
      if (reads_a && reads_b) out.of_both.push_back(f);
      else if (reads_a) out.of_a.push_back(f);
      else if (reads_b) out.of_b.push_back(f);
      else out.folded_standing += folded_[f];
    }
    return out;
  }
  // For each of v's trial points (with w where it is), the folds among
  // `faces` (which only v's move moves), -1 where one is newly folded.
  // v_first: v is the pair's a (place_both takes a first).
  std::vector<int> folds_alone(const std::vector<int32_t>& faces, int32_t v, const std::vector<Change>& at,
                               const Change& was_v, int32_t w, const Change& was_w, bool v_first,
                               const std::vector<int32_t>& points, const std::vector<Vec3>& judged,
                               const Shares& shares) {
    std::vector<int> out(at.size(), -1);
    for (size_t i = 0; i < at.size(); ++i) {
      if (at[i].home < 0) continue;
      if (v_first)
        place_both(v, at[i], was_v, w, was_w, was_w, points, judged, shares);
      else
        place_both(w, was_w, was_w, v, at[i], was_v, points, judged, shares);
      out[i] = folds_in(faces, int(faces.size()));
    }
    place_both(v, was_v, was_v, w, was_w, was_w, points, judged, shares);  // back as they were
    return out;
  }

  // a and b placed; the points judged (`points`, as they were in `judged`)
  // moved by their shares of both moves.
  void place_both(int32_t a, const Change& ca, const Change& was_a, int32_t b, const Change& cb, const Change& was_b,
                  const std::vector<int32_t>& points, const std::vector<Vec3>& judged, const Shares& shares) {
    set(a, ca), set(b, cb);
    if (!limit_) return;
    const Vec3 da = ca.p - was_a.p, db = cb.p - was_b.p;
    for (size_t i = 0; i < points.size(); ++i) {
      const Vec3 q = judged[i] + shares.a[i] * da + shares.b[i] * db;
      for (int k = 0; k < 3; ++k) (*J_)[3 * size_t(points[i]) + k] = q[k];
    }
  }

  // Vertex v placed as c; with the limit judged, its limit points moved
  // from where they were (`judged`, with v as `was`) by their shares of the
  // move.
  void place(int32_t v, const Change& c, const Change& was, const std::vector<Vec3>& judged) {
    set(v, c);
    if (!limit_) return;  // the vertex itself is judged
    const auto& shares = moved_by(v);
    for (size_t i = 0; i < shares.size(); ++i) {
      const Vec3 q = judged[i] + shares[i].second * (c.p - was.p);
      for (int k = 0; k < 3; ++k) (*J_)[3 * size_t(shares[i].first) + k] = q[k];
    }
  }

  const ForwardMap& m_;
  const InverseMap& inverse_;
  const TriangleTree& original_tree_;  // the original triangles (OriginalIndex)
  const std::vector<Vec3>& normals_;   // the original triangles' area normals
  const double step_;  // one lattice step, in barycentric units
  const std::vector<double>* steps_ = &kSteps;  // the moves tried, in lattice steps
  std::vector<double>& V_;
  const std::vector<int32_t>& F_;
  std::vector<int32_t>& vf_;  // each vertex's base face: an edge point may move into the face across
  std::vector<double>& vb_;
  std::vector<int32_t>& home_;  // the original triangle each remesh vertex lies in
  const std::vector<char>& on_crease_;  // vertices that stay on their base edge (features, boundaries)
  const Progress& progress_;            // polled between vertices: a cancel throws
  static constexpr const char* kStage = kRemeshStage;
  const LoopLimit* limit_ = nullptr;  // set: the vertices' Loop limit is judged, not the vertices
  std::vector<double>* J_;            // the points judged: V_ itself, or the limit points
  const std::vector<int32_t>* JF_;    // the faces judged: F_ itself, or the refined limit's
  int64_t per_ = 1;                   // faces judged per remesh face (4^levels of refinement)
  VertexFaces refined_at_;            // each refined limit point's faces, with refinement
  const VertexFaces* judged_at_;      // each judged point's faces: at_, or refined_at_
  std::unordered_map<int32_t, std::vector<std::pair<int32_t, double>>> influence_;
  std::vector<int32_t> face_stamp_, region_;
  int32_t stamp_now_ = 0;
  VertexFaces at_;  // each remesh vertex's faces
  std::vector<char> folded_;
  std::vector<double> far_;  // each judged face's centroid's squared distance to the original
  VertexFaces hosted_;        // the fit: each remesh face's original vertices (host_original_vertices)
  std::vector<double> hosted_far_;  // and the farthest one's squared distance to it
  // Kept moves so far, the count when each face last changed, and the
  // count when each pair (with its moves) last found nothing.
  int64_t epoch_ = 0;
  std::vector<int64_t> changed_at_;
  std::map<std::tuple<int32_t, int32_t, const std::vector<double>*>, int64_t> tried_;
};

}  // namespace

UntangleStats untangle(const ForwardMap& map, const InverseMap& inverse, int levels, std::vector<double>& vertices,
                       const std::vector<int32_t>& faces, std::vector<int32_t>& vertex_face,
                       std::vector<double>& vertex_bary, std::vector<int32_t>& home, const std::vector<char>& on_crease,
                       const Progress& progress, const LoopLimit* limit, std::vector<double>* limit_positions,
                       const OriginalIndex* index, bool fit, bool widen) {
  if (limit && !limit_positions) throw std::invalid_argument("untangle: a limit needs limit_positions");
  if (faces.empty() || map.original.num_faces == 0) {
    if (limit) *limit_positions = limit->positions(vertices);
    return {};
  }
  std::unique_ptr<OriginalIndex> own;
  if (!index) index = (own = std::make_unique<OriginalIndex>(map.original)).get();
  // One search tree and one set of rings for both passes.
  Untangler u(map, inverse, *index, levels, vertices, faces, vertex_face, vertex_bary, home, on_crease, progress);
  // What is widened: what the user gets, or with refinement the control mesh
  // (the refined limit's faces are not the remesh's).
  UntangleStats plain = u.run(widen && (!limit || limit->levels() > 0));
  if (!limit) {
    if (fit) {
      plain.vertices_fitted = u.fit();
      plain.folded_after = u.folds_left();  // a fit move may mend a fold too
    }
    return plain;
  }
  u.judge_limit(*limit, *limit_positions);
  UntangleStats st = u.run(widen && limit->levels() == 0);
  st.vertices_moved += plain.vertices_moved;
  st.vertices_widened += plain.vertices_widened;
  return st;
}

}  // namespace ecmaps
