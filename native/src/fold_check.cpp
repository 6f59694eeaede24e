// fold_check: the exact orientation check of every original triangle's image
// (see fold_check.h). check_folds() reads only the final arrays, through a
// base adjacency of its own, so that a mistake in the code that built the map
// cannot hide here.
#include "ecmaps/fold_check.h"

#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "ecmaps/threads.h"

namespace ecmaps {
namespace {

constexpr int kMaxUnfoldDepth = 8;  // base faces between corners, at most, for the unfolded path

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

int corner_in(const Face& t, int32_t v) { return t[0] == v ? 0 : t[1] == v ? 1 : t[2] == v ? 2 : -1; }

// A corner's image: the base vertices it weighs (its support, 1 to 3 of them)
// and their weights; it lies in every base face that holds its support.
struct Support {
  int n = 0;
  std::array<int32_t, 3> v{};
  std::array<double, 3> w{};
  double weight_of(int32_t x) const {
    for (int i = 0; i < n; ++i)
      if (v[i] == x) return w[i];
    return 0.0;
  }
};

Support support_of(const Face& t, const Eigen::Vector3d& bary) {
  Support s;
  for (int k = 0; k < 3; ++k)
    if (bary[k] > kBaryZero) s.v[s.n] = t[k], s.w[s.n] = bary[k], ++s.n;
  return s;
}

bool holds(const Face& t, const Support& s) {
  for (int i = 0; i < s.n; ++i)
    if (corner_in(t, s.v[i]) < 0) return false;
  return true;
}

// The faces that hold a corner: its face, the one across its edge, or (a
// corner at a base vertex) that vertex's faces, borrowed from the base.
struct Holders {
  const std::vector<int32_t>* list = nullptr;
  std::vector<int32_t> own;
  const std::vector<int32_t>& faces() const { return *list; }
};

void holders_of(const FoldBase& base, const ImageCorner& c, const Support& s, Holders& out) {
  out.own.clear();
  out.list = &out.own;
  if (s.n == 3) {
    out.own.push_back(c.face);
  } else if (s.n == 2) {
    out.own.push_back(c.face);
    const Face t = base.face(c.face);
    const int k = corner_in(t, s.v[0]), j = corner_in(t, s.v[1]);
    const int32_t g = base.across(c.face, (k + 1) % 3 == j ? k : j);
    if (g >= 0) out.own.push_back(g);
  } else if (s.n == 1) {
    out.list = &base.faces_around(s.v[0]);
  }
}

// A face that holds corner s and has u as a vertex, or -1.
int32_t holder_around(const FoldBase& base, const Support& s, const Holders& h, int32_t u) {
  if (s.n == 1 && s.v[0] != u) {
    // Faces joining the corner's vertex and u: look among the smaller star.
    const auto& a = base.faces_around(s.v[0]);
    const auto& b = base.faces_around(u);
    const int32_t other = a.size() <= b.size() ? u : s.v[0];
    for (int32_t g : a.size() <= b.size() ? a : b)
      if (corner_in(base.face(g), other) >= 0) return g;
    return -1;
  }
  for (int32_t g : h.faces())
    if (corner_in(base.face(g), u) >= 0) return g;
  return -1;
}

// The determinant of three points over their longest side squared (0 for a
// triangle squashed to a point).
double relative_orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double longest = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  return longest > 0 ? cross2(b - a, c - a) / longest : 0.0;
}

double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Face t laid out isometrically: its corners in the plane, in its own order.
std::array<Vec2, 3> flat_face(const FoldBase& base, const Face& t) {
  const Vec3 A = base.position(t[0]), B = base.position(t[1]), C = base.position(t[2]);
  const Vec3 ab = B - A, ac = C - A;
  const double len = ab.norm();
  if (!(len > 0)) return {Vec2(0, 0), Vec2(0, 0), Vec2(ac.norm(), 0)};
  return {Vec2(0, 0), Vec2(len, 0), Vec2(ab.dot(ac) / len, ab.cross(ac).norm() / len)};
}

// The face across edge k of a laid-out face, laid out beside it: the shared
// corners where they are, the third on the other side of that edge.
std::array<Vec2, 3> unfold_across(const FoldBase& base, const Face& t, const std::array<Vec2, 3>& at, int k,
                                  const Face& g) {
  const int32_t va = t[k], vb = t[(k + 1) % 3];
  const int ga = corner_in(g, va), gb = corner_in(g, vb), gc = 3 - ga - gb;
  const Vec2 A = at[k], B = at[(k + 1) % 3];
  const Vec3 PA = base.position(va), ab3 = base.position(vb) - PA, ac3 = base.position(g[gc]) - PA;
  std::array<Vec2, 3> out;
  out[ga] = A, out[gb] = B;
  const double len = ab3.norm();
  const Vec2 x = (B - A) / std::max((B - A).norm(), 1e-300), y(x.y(), -x.x());  // g lies right of A -> B
  out[gc] = len > 0 ? A + (ab3.dot(ac3) / len) * x + (ab3.cross(ac3).norm() / len) * y : A;
  return out;
}

Vec2 place(const Face& t, const std::array<Vec2, 3>& layout, const Support& s) {
  return s.weight_of(t[0]) * layout[0] + s.weight_of(t[1]) * layout[1] + s.weight_of(t[2]) * layout[2];
}

}  // namespace

// u's fan: per fan face k = (u, a_k, a_k+1), the angle theta_k at u, the radii
// |u a_k| and |u a_k+1|, and phi_k, the angle of a_k around u from the fan's
// start; and the z^a images of a_k and a_k+1. A closed fan's z^a chart does
// not depend on where it is cut (a full turn maps to 2 pi: the cut only
// rotates it), so those images are laid out once, from the fan's start.
struct FoldBase::FanLayout {
  std::vector<int32_t> faces;
  bool closed = false;
  std::vector<Face> t;
  std::vector<int> cu;  // u's corner in t[k]
  std::vector<double> theta, phi, ra, rb;
  double a = 1.0;       // the z^a exponent
  double unit = 1.0;    // the fan's longest radius: z^a of r / unit, so that no power over- or underflows
  // The z^a images of a_k and a_k+1, laid out when first read (pow and
  // sincos are most of a layout's cost, and a reading uses few faces).
  mutable std::vector<uint8_t> has_z;
  mutable std::vector<Vec2> za, zb;
  const Vec2& z_of(int k, bool second) const {
    if (!has_z[k]) {
      const double s0 = a * phi[k], s1 = a * phi[k + 1];
      za[k] = std::pow(ra[k] / unit, a) * Vec2(std::cos(s0), std::sin(s0));
      zb[k] = std::pow(rb[k] / unit, a) * Vec2(std::cos(s1), std::sin(s1));
      has_z[k] = 1;
    }
    return second ? zb[k] : za[k];
  }
  int slot(int32_t f) const {  // face -> k (fans are small: a scan)
    for (size_t k = 0; k < faces.size(); ++k)
      if (faces[k] == f) return int(k);
    return -1;
  }
};

FoldBase::FoldBase() = default;
FoldBase::~FoldBase() = default;

void FoldBase::forget_fans() const { fan_slot_.clear(); }

const FoldBase::FanLayout& FoldBase::fan_layout(int32_t u) const {
  // Laid out already: only read (check_folds reads on several threads once
  // every fan is laid out).
  if (const auto found = fan_slot_.find(u); found != fan_slot_.end()) return *fan_pool_[found->second];
  auto [it, added] = fan_slot_.try_emplace(u, int32_t(fan_slot_.size()));
  if (size_t(it->second) >= fan_pool_.size()) fan_pool_.push_back(std::make_unique<FanLayout>());
  FanLayout& l = *fan_pool_[it->second];
  if (!added) return l;
  fan(u, l.faces, l.closed);
  const int n = int(l.faces.size());
  const Vec3 U = position(u);
  l.t.resize(n), l.cu.resize(n), l.theta.resize(n), l.phi.assign(n + 1, 0.0), l.ra.resize(n), l.rb.resize(n);
  l.has_z.assign(n, 0), l.za.resize(n), l.zb.resize(n);
  for (int k = 0; k < n; ++k) {
    l.t[k] = face(l.faces[k]);
    l.cu[k] = corner_in(l.t[k], u);
    const Vec3 a = position(l.t[k][(l.cu[k] + 1) % 3]) - U, b = position(l.t[k][(l.cu[k] + 2) % 3]) - U;
    l.theta[k] = angle_between(a, b);
    l.phi[k + 1] = l.phi[k] + l.theta[k];
    l.ra[k] = a.norm(), l.rb[k] = b.norm();
  }
  const double total = l.phi[n];
  l.a = total > 0 ? (l.closed ? 2 * M_PI : M_PI) / total : 1.0;
  l.unit = 0.0;
  for (int k = 0; k < n; ++k) l.unit = std::max({l.unit, l.ra[k], l.rb[k]});
  if (!(l.unit > 0)) l.unit = 1.0;
  return l;
}

namespace {

// One image's corners in u's fan (each in the fan face in_face[i]): their
// weights on the ring vertices of that face, and the face's slot.
struct InFan {
  std::array<int, 3> slot{};
  std::array<double, 3> wa{}, wb{};
};

bool in_fan(const FoldBase::FanLayout& l, const std::array<Support, 3>& s, const std::array<int32_t, 3>& in_face,
            InFan& out) {
  if (!(l.faces.size() && l.phi.back() > 0)) return false;
  for (int i = 0; i < 3; ++i) {
    const int k = out.slot[i] = l.slot(in_face[i]);
    if (k < 0) return false;
    out.wa[i] = s[i].weight_of(l.t[k][(l.cu[k] + 1) % 3]), out.wb[i] = s[i].weight_of(l.t[k][(l.cu[k] + 2) % 3]);
  }
  return true;
}

// The orientation in u's z^a chart (fold_check.h): each fan face mapped
// linearly onto the z^a images of its corners.
double za_reading(const FoldBase::FanLayout& l, const InFan& c) {
  std::array<Vec2, 3> chart;
  for (int i = 0; i < 3; ++i) chart[i] = c.wa[i] * l.z_of(c.slot[i], false) + c.wb[i] * l.z_of(c.slot[i], true);
  return relative_orientation(chart[0], chart[1], chart[2]);
}

// The orientation in u's fan laid out isometrically, a closed fan cut at the
// ring edge nearest the middle of the largest angular gap between the
// corners that holds one; false when the corners leave no ring edge to cut at.
bool isometric_reading(const FoldBase::FanLayout& l, const InFan& c, double& isometric) {
  const int n = int(l.faces.size());
  const double total = l.phi[n];
  std::array<double, 3> r{}, angle{};
  for (int i = 0; i < 3; ++i) {
    const int k = c.slot[i];
    const Vec2 p = c.wa[i] * Vec2(l.ra[k], 0) + c.wb[i] * l.rb[k] * Vec2(std::cos(l.theta[k]), std::sin(l.theta[k]));
    r[i] = p.norm();
    angle[i] = l.phi[k] + (r[i] > 0 ? std::atan2(p.y(), p.x()) : 0.0);
  }
  double cut = 0.0;
  if (l.closed) {
    std::array<double, 3> around{};
    int m = 0;
    for (int i = 0; i < 3; ++i)
      if (r[i] > 0) around[m++] = angle[i];
    if (m == 0) return isometric = 0, true;  // every corner at u
    std::sort(around.begin(), around.begin() + m);
    double best_gap = -1;
    for (int g = 0; g < m; ++g) {
      const double from = around[g], to = g + 1 < m ? around[g + 1] : around[0] + total;
      if (to - from <= best_gap) continue;
      // The ring edges inside (from, to): phi is increasing, so search it.
      const double middle = 0.5 * (from + to);
      double pick = -1;
      for (double shift : {0.0, total}) {
        auto lo = std::upper_bound(l.phi.begin(), l.phi.begin() + n, from - shift);
        for (auto it = lo; it != l.phi.begin() + n && *it + shift < to; ++it) {
          const double ring = *it + shift;
          if (pick < 0 || std::abs(ring - middle) < std::abs(pick - middle)) pick = ring;
          if (ring > middle) break;  // later ones are farther from the middle
        }
      }
      if (pick >= 0) best_gap = to - from, cut = std::fmod(pick, total);
    }
    if (best_gap < 0) return false;  // no ring edge between the corners to cut at
  }
  std::array<Vec2, 3> iso;
  for (int i = 0; i < 3; ++i) {
    const double psi = l.closed ? std::fmod(angle[i] - cut + 2 * total, total) : angle[i];
    iso[i] = r[i] * Vec2(std::cos(psi), std::sin(psi));
  }
  isometric = relative_orientation(iso[0], iso[1], iso[2]);
  return true;
}

// The faces from corner 0's face to the others' unfolded into one plane along
// a breadth-first tree across base edges; false when they are too far apart.
bool unfolded_reading(const FoldBase& base, int32_t root, const std::array<Support, 3>& s, double& orientation) {
  struct Laid {
    int32_t face;
    Face t;
    std::array<Vec2, 3> at;  // its corners, in face order
    int depth;
  };
  std::vector<Laid> laid;
  std::unordered_map<int32_t, int> index;
  const Face root_t = base.face(root);
  laid.push_back({root, root_t, flat_face(base, root_t), 0});
  index[root] = 0;
  std::array<int, 3> found = {0, -1, -1};
  std::queue<int> todo;
  todo.push(0);
  while (!todo.empty() && (found[1] < 0 || found[2] < 0)) {
    const Laid cur = laid[todo.front()];
    todo.pop();
    if (cur.depth >= kMaxUnfoldDepth) continue;
    for (int k = 0; k < 3; ++k) {
      const int32_t g = base.across(cur.face, k);
      if (g < 0 || index.count(g)) continue;
      // g shares the edge (t[k], t[k+1]) and runs it the other way.
      const Face gt = base.face(g);
      if (corner_in(gt, cur.t[k]) < 0 || corner_in(gt, cur.t[(k + 1) % 3]) < 0) continue;
      Laid next{g, gt, unfold_across(base, cur.t, cur.at, k, gt), cur.depth + 1};
      index[g] = int(laid.size());
      laid.push_back(next);
      todo.push(int(laid.size()) - 1);
      for (int i = 1; i < 3; ++i)
        if (found[i] < 0 && holds(gt, s[i])) found[i] = int(laid.size()) - 1;
    }
  }
  if (found[1] < 0 || found[2] < 0) return false;
  std::array<Vec2, 3> p;
  for (int i = 0; i < 3; ++i) p[i] = place(laid[found[i]].t, laid[found[i]].at, s[i]);
  orientation = relative_orientation(p[0], p[1], p[2]);
  return true;
}

// The compact base domain as the check reads it.
class CompactBase : public FoldBase {
 public:
  explicit CompactBase(const MeshView& b) : b_(b), across_(b.num_faces), fan_(b.num_vertices), closed_(b.num_vertices) {
    std::unordered_map<int64_t, int32_t> directed;  // edge (x, y) -> the face that runs it
    directed.reserve(size_t(3 * b.num_faces));
    auto key = [&](int32_t x, int32_t y) { return int64_t(x) * b.num_vertices + y; };
    for (int32_t f = 0; f < b.num_faces; ++f)
      for (int k = 0; k < 3; ++k) directed[key(b.faces[3 * f + k], b.faces[3 * f + (k + 1) % 3])] = f;
    // next[u]: ring vertex a -> the face (u, a, y) of u's fan.
    std::vector<std::vector<std::pair<int32_t, int32_t>>> next(b.num_vertices);
    for (int32_t f = 0; f < b.num_faces; ++f)
      for (int k = 0; k < 3; ++k) {
        const int32_t u = b.faces[3 * f + k], a = b.faces[3 * f + (k + 1) % 3];
        auto it = directed.find(key(a, u));
        across_[f][k] = it == directed.end() ? -1 : it->second;
        next[u].push_back({a, f});
      }
    for (int32_t u = 0; u < b.num_vertices; ++u) {
      auto& fs = next[u];
      if (fs.empty()) continue;
      std::sort(fs.begin(), fs.end());
      auto face_from = [&](int32_t a) {
        auto it = std::lower_bound(fs.begin(), fs.end(), std::make_pair(a, int32_t(-1)));
        return it != fs.end() && it->first == a ? it->second : -1;
      };
      // An open fan starts at the face whose first ring vertex ends no face of u.
      int32_t first = fs[0].second;
      closed_[u] = 1;
      for (const auto& [a, f] : fs)
        if (!directed.count(key(a, u))) first = f, closed_[u] = 0;
      for (int32_t f = first; f >= 0 && fan_[u].size() < fs.size();) {
        fan_[u].push_back(f);
        const Face t = face(f);
        f = face_from(t[(corner_in(t, u) + 2) % 3]);
        if (f == first) break;
      }
    }
  }
  Face face(int32_t f) const override { return {b_.faces[3 * f], b_.faces[3 * f + 1], b_.faces[3 * f + 2]}; }
  Vec3 position(int32_t v) const override { return b_.vertex(v); }
  int32_t across(int32_t f, int k) const override { return across_[f][k]; }
  const std::vector<int32_t>& faces_around(int32_t u) const override { return fan_[u]; }
  void fan(int32_t u, std::vector<int32_t>& faces, bool& closed) const override {
    faces = fan_[u];
    closed = closed_[u] != 0;
  }

 private:
  const MeshView& b_;
  std::vector<std::array<int32_t, 3>> across_;
  std::vector<std::vector<int32_t>> fan_;
  std::vector<uint8_t> closed_;
};

}  // namespace

double image_reading(const FoldBase& base, const std::array<ImageCorner, 3>& corners, FoldLayout& layout,
                     bool only_if_folded) {
  thread_local std::array<Holders, 3> holders;
  thread_local std::vector<int32_t> shared;
  std::array<Support, 3> s;
  for (int i = 0; i < 3; ++i) {
    if (corners[i].face < 0) return layout = FoldLayout::Unreached, NAN;
    s[i] = support_of(base.face(corners[i].face), corners[i].bary);
    holders_of(base, corners[i], s[i], holders[i]);
  }
  // Candidates come from the corner with the fewest holders (a corner at a
  // vertex of high valence would make every step slow).
  int m = 0;
  for (int i = 1; i < 3; ++i)
    if (holders[i].faces().size() < holders[m].faces().size()) m = i;
  // One face holds all three corners: that face laid flat.
  for (int32_t g : holders[m].faces()) {
    const Face t = base.face(g);
    if (holds(t, s[0]) && holds(t, s[1]) && holds(t, s[2])) {
      layout = FoldLayout::OneFace;
      const auto flat = flat_face(base, t);
      return relative_orientation(place(t, flat, s[0]), place(t, flat, s[1]), place(t, flat, s[2]));
    }
  }
  // Base vertices around which every corner has a face.
  shared.clear();
  for (int32_t g : holders[m].faces()) {
    const Face t = base.face(g);
    shared.insert(shared.end(), t.begin(), t.end());
  }
  std::sort(shared.begin(), shared.end());
  shared.erase(std::unique(shared.begin(), shared.end()), shared.end());
  bool around_any = false;
  double reading = std::numeric_limits<double>::infinity();
  for (int32_t u : shared) {
    std::array<int32_t, 3> in_face{};
    bool around = true;
    for (int i = 0; i < 3 && around; ++i) around = (in_face[i] = holder_around(base, s[i], holders[i], u)) >= 0;
    if (!around) continue;
    around_any = true;
    // Folded when both layouts around some such u read it clearly negative:
    // the base's own geometry and a chart the map is read in agree on it.
    const FoldBase::FanLayout& l = base.fan_layout(u);
    InFan c;
    if (!in_fan(l, s, in_face, c)) continue;
    const double za = za_reading(l, c);
    if (only_if_folded && !(za < -kFoldTolerance)) {
      reading = std::min(reading, za);  // not folded around u, whatever the other layout says
      continue;
    }
    double isometric;
    if (isometric_reading(l, c, isometric)) reading = std::min(reading, std::max(isometric, za));
  }
  if (around_any) {
    layout = FoldLayout::AroundVertex;
    return std::isfinite(reading) ? reading : (layout = FoldLayout::Unreached, NAN);
  }
  double orientation;
  if (unfolded_reading(base, corners[0].face, s, orientation)) return layout = FoldLayout::AcrossFaces, orientation;
  return layout = FoldLayout::Unreached, NAN;
}

FoldCheck check_folds(const MeshView& original, const MeshView& base, const int32_t* vertex_face,
                      const double* vertex_bary, const Progress& progress, int threads) {
  const CompactBase b(base);
  // Every fan laid out first, z^a images included, so that the threads
  // below only read the base.
  for (int32_t u = 0; u < base.num_vertices; ++u) {
    if (b.faces_around(u).empty()) continue;
    const FoldBase::FanLayout& l = b.fan_layout(u);
    for (size_t k = 0; k < l.faces.size(); ++k) l.z_of(int(k), false);
  }
  // Fixed chunks, each counting into its own result, joined in chunk order:
  // the same result (and folded_faces in ascending order) for any thread count.
  constexpr int kChunks = 16;
  std::vector<FoldCheck> parts(kChunks);
  for_chunks(original.num_faces, kChunks, threads, progress, "fold_check",
             [&](int chunk, int64_t begin, int64_t end, const std::function<bool()>& go_on) {
               FoldCheck& out = parts[size_t(chunk)];
               for (int64_t f = begin; f < end && go_on(); ++f) {
                 const Face of = original.face(f);
                 std::array<ImageCorner, 3> c;
                 for (int i = 0; i < 3; ++i)
                   c[i] = {vertex_face[of[i]],
                           Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(vertex_bary + 3 * int64_t(of[i])))};
                 FoldLayout layout;
                 const double reading = image_reading(b, c, layout);
                 switch (layout) {
                   case FoldLayout::OneFace: ++out.in_one_face; break;
                   case FoldLayout::AroundVertex: ++out.around_vertex; break;
                   case FoldLayout::AcrossFaces: ++out.across_faces; break;
                   case FoldLayout::Unreached: ++out.unreached; continue;
                 }
                 out.worst = std::min(out.worst, reading);
                 if (reading < -kFoldTolerance) ++out.folded, out.folded_faces.push_back(int32_t(f));
               }
             });
  FoldCheck out;
  for (const FoldCheck& p : parts) {
    out.in_one_face += p.in_one_face, out.around_vertex += p.around_vertex, out.across_faces += p.across_faces;
    out.unreached += p.unreached, out.folded += p.folded;
    out.worst = std::min(out.worst, p.worst);
    out.folded_faces.insert(out.folded_faces.end(), p.folded_faces.begin(), p.folded_faces.end());
  }
  return out;
}

}  // namespace ecmaps
