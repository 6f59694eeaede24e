// surface_map: the atomic mapping of one collapse (paper §2.3). See surface_map.h.
#include "ecmaps/surface_map.h"

#include <algorithm>
#include <functional>
#include <cmath>

#include "ecmaps/flatten.h"
#include "ecmaps/fold_check.h"
#include "ecmaps/geometry.h"

namespace ecmaps {
namespace {

// A point may sit this far outside a collapsed triangle (in barycentric terms,
// rounding only) and still be located in it.
constexpr double kLocateTolerance = 1e-9;
// A point this far inside a collapsed triangle (barycentric) is in no other
// triangle of the fan, whatever the rounding: the search for it stops there.
constexpr double kClearlyInside = 1e-6;
// Signed image area, relative to the longest image edge squared, that an image
// must exceed. Zero is refused too: a triangle with two edges on one chain (an
// ear on a boundary) whose corners all land on one straight base edge has a
// degenerate image, and the map would no longer be injective there.
constexpr double kOrientationTolerance = 1e-12;
// Below this length the sum of the unit normals under an image (faces on the
// two sides of a knife-thin fold) gives no reliable "outside": unverifiable.
constexpr double kMinReferenceNormal = 1e-3;

}  // namespace

// The working mesh as fold_check reads a base. In a part's collapse it gives
// only what the part owns: a vertex's faces when its whole fan is homed in
// the part, and the face across an edge found from such a vertex; anything
// else is out of reach (another thread may be changing it), and the reading
// is not trusted (the collapse is deferred).
class SurfaceMap::WorkingBase : public FoldBase {
 public:
  const CollapseMesh* mesh = nullptr;
  const std::vector<uint8_t>* vertex_home = nullptr;  // with `part`: the part's own vertices
  int part = -1;                                      // -1: the whole mesh is in reach
  mutable bool reached = true;

  Face face(int32_t f) const override { return mesh->face(f); }
  Vec3 position(int32_t v) const override { return mesh->position(v); }
  int32_t across(int32_t f, int k) const override {
    const Face& t = mesh->face(f);
    int32_t x = t[k], y = t[(k + 1) % 3];
    if (!owns(x)) std::swap(x, y);
    if (!in_reach(x)) return -1;
    int32_t both[2];
    const int n = mesh->shared_faces(x, y, both);
    return n == 2 ? (both[0] == f ? both[1] : both[0]) : -1;
  }
  const std::vector<int32_t>& faces_around(int32_t u) const override {
    static const std::vector<int32_t> none;
    return in_reach(u) ? mesh->vertex_faces(u) : none;
  }
  void fan(int32_t u, std::vector<int32_t>& faces, bool& closed) const override {
    faces.clear();
    closed = false;
    if (in_reach(u) && mesh->ring(u, ring_)) faces = ring_.faces, closed = ring_.closed;
  }

 private:
  bool owns(int32_t v) const { return part < 0 || (*vertex_home)[v] == part; }
  bool in_reach(int32_t v) const { return owns(v) || (reached = false); }
  mutable Ring ring_;
};

SurfaceMap::Worker::Worker() : base(std::make_unique<WorkingBase>()) {}
SurfaceMap::Worker::Worker(Worker&&) noexcept = default;
SurfaceMap::Worker::~Worker() = default;

const char* refusal_name(Refusal r) {
  switch (r) {
    case Refusal::None:
      return "none";
    case Refusal::Topology:
      return "topology";
    case Refusal::FeatureRule:
      return "feature_rule";
    case Refusal::SharpTurn:
      return "sharp_turn";
    case Refusal::BoundaryReach:
      return "boundary_reach";
    case Refusal::Flip3D:
      return "flip_3d";
    case Refusal::Inverted2D:
      return "inverted_2d";
    case Refusal::Unlocated:
      return "unlocated";
    case Refusal::Orientation:
      return "orientation";
    default:
      return "unknown";
  }
}

// The z^a flattening of one end's 1-ring, and the collapsed triangles of that
// side: ring faces that do not contain the other end, with V* as their centre.
struct SurfaceMap::Chart {
  int32_t centre = -1;
  Ring ring;
  std::vector<Vec2> z;
  Vec2 vstar = Vec2::Zero();
  std::vector<int> kept;  // ring face indices that survive the collapse

  // Where barycentric w of ring face i (the face's own corner order) lies.
  Vec2 position_at(const CollapseMesh& mesh, int i, const Eigen::Vector3d& w) const {
    const int c = corner_of(mesh.face(ring.faces[i]), centre);
    const int next = i + 1 == int(ring.verts.size()) ? 0 : i + 1;
    return w[c == 2 ? 0 : c + 1] * z[i] + w[c == 0 ? 2 : c - 1] * z[next];
  }
  Vec2 position(const CollapseMesh& mesh, int32_t face, const Eigen::Vector3d& w) const {
    return position_at(mesh, int(std::find(ring.faces.begin(), ring.faces.end(), face) - ring.faces.begin()), w);
  }
};

SurfaceMap::SurfaceMap(const MeshView& original, const FeatureGraph& features)
    : original_(original),
      original_kind_(features.kind),
      points_(original.num_vertices, original.num_faces),
      constraints_(features.constraint_neighbours),
      workers_(1),
      normal_cache_(original.num_vertices),
      face_normal_cache_(original.num_faces),
      normal_stamp_(original.num_vertices, 0),
      face_normal_stamp_(original.num_faces, 0) {
  Worker& w = workers_[0];
  w.stamp.assign(original.num_faces, 0);
  w.moved_stamp.assign(original.num_vertices, 0);
  w.moved_slot.assign(original.num_vertices, 0);
  vertex_faces_ = vertex_faces(original.faces, original.num_faces, original.num_vertices);
}

bool SurfaceMap::build_chart(const CollapseMesh& mesh, int32_t centre, int32_t other, Chart& chart) const {
  chart.centre = centre;
  if (!mesh.ring(centre, chart.ring)) return false;
  Ring& r = chart.ring;
  const int n = int(r.verts.size());
  // Closed rings start at the other end, which the flattening puts on +X.
  int io = other >= 0 ? r.index_of(other) : -1;
  if (r.closed && io > 0) {
    std::rotate(r.verts.begin(), r.verts.begin() + io, r.verts.end());
    std::rotate(r.faces.begin(), r.faces.begin() + io, r.faces.end());
  }
  std::array<int, 2> split = {-1, -1};
  const auto& cn = constraints_.neighbours(centre);
  if (r.closed && cn.size() == 2) split = {r.index_of(cn[0]), r.index_of(cn[1])};
  thread_local std::vector<Vec3> ring_pos;  // per thread, keeping its capacity: no allocation per chart
  ring_pos.resize(n);
  for (int i = 0; i < n; ++i) ring_pos[i] = mesh.position(r.verts[i]);
  if (!za_flatten(mesh.position(centre), ring_pos, r.closed, split, chart.z)) return false;
  chart.kept.clear();
  const int nf = int(r.faces.size());
  for (int i = 0; i < nf; ++i)
    if (r.verts[i] != other && r.verts[(i + 1) % n] != other) chart.kept.push_back(i);
  return true;
}

void MapCounters::add(const MapCounters& o) {
  orientation_checks += o.orientation_checks, orientation_unplaced += o.orientation_unplaced;
  snapped_points += o.snapped_points, two_chart_collapses += o.two_chart_collapses;
  joint_chart_collapses += o.joint_chart_collapses, projected_chart_collapses += o.projected_chart_collapses;
  removals += o.removals, relocations += o.relocations, flips += o.flips;
  exact_refusals += o.exact_refusals;
}

MapCounters SurfaceMap::counters() const {
  MapCounters sum;
  for (const Worker& w : workers_) sum.add(w.counters);
  return sum;
}

void SurfaceMap::begin_parts(int workers, const std::vector<uint8_t>& vertex_home,
                             const std::vector<uint8_t>& face_home) {
  while (int(workers_.size()) < workers) {
    Worker w;
    w.stamp.assign(original_.num_faces, 0);
    w.moved_stamp.assign(original_.num_vertices, 0);
    w.moved_slot.assign(original_.num_vertices, 0);
    workers_.push_back(std::move(w));
  }
  point_home_.resize(points_.at.size());
  for (size_t q = 0; q < points_.at.size(); ++q)
    point_home_[q] = points_.at[q].face >= 0 ? face_home[points_.at[q].face] : vertex_home[points_.at[q].vertex_of];
  vertex_home_ = vertex_home;
}

void SurfaceMap::end_parts() {
  point_home_.clear();
  point_home_.shrink_to_fit();
  vertex_home_.clear();
  vertex_home_.shrink_to_fit();
}

Refusal SurfaceMap::try_collapse(CollapseMesh& mesh, const CollapseMove& m, double min_normal_cos, PartWork* part) {
  const int32_t a = m.a, b = m.b;
  if (!mesh.can_collapse(a, b)) return Refusal::Topology;
  // A chain collapse b -> a must not close a constraint loop of length < 3.
  if (constraints_.kind(b) == VertexKind::Chain && constraints_.has_edge(a, b) &&
      constraints_.has_edge(a, constraints_.other(b, a)))
    return Refusal::Topology;
  double quality;
  if (!m.checked_in_space && !mesh.collapsed_triangles_ok(a, b, m.target, min_normal_cos, quality))
    return Refusal::Flip3D;

  // The related faces R_f as they are before the collapse (also for the joint chart).
  // Kept per thread: the arrays keep their capacity from one collapse to the next.
  thread_local Collapse c;
  thread_local std::vector<int32_t> related;
  thread_local std::vector<Placement> moved;
  c.move = m;
  c.sources.clear();
  c.deleted.clear();
  related = mesh.vertex_faces(a);
  for (int32_t f : mesh.vertex_faces(b))
    if (std::find(related.begin(), related.end(), f) == related.end()) related.push_back(f);
  begin_edit(mesh, related, b, c.edit);
  c.old_a = mesh.position(a);

  // Path 1, the paper's: the z^a charts of both ends.
  moved.clear();
  Refusal first = two_chart_placements(mesh, m, moved, c.sources);
  commit(mesh, c);
  Worker& worker = workers_[part ? part->worker : 0];
  if (first == Refusal::None && apply_if_oriented(mesh, c, moved, part)) {
    ++worker.counters.two_chart_collapses;
    return Refusal::None;
  }
  // The check needed an image outside this part: nothing is decided here.
  auto deferred = [&] {
    if (!part || !part->deferred) return false;
    take_back(mesh, c.edit);
    return true;
  };
  if (deferred()) return Refusal::None;
  // Paths 2 and 3 (docs/DESIGN.md decision 1): one chart of the merged ring around V*,
  // by z^a, then projected along the star's normal.
  for (bool projected : {false, true}) {
    // Chains stay straight only in z^a: a chain vertex b (its list before the
    // collapse, kept in constraint_before) never takes the projected path.
    if (projected && !c.edit.constraint_before.back().second.empty()) break;
    moved.clear();
    c.sources.clear();
    if (joint_chart_placements(mesh, c, moved, projected) == Refusal::None && apply_if_oriented(mesh, c, moved, part)) {
      ++(projected ? worker.counters.projected_chart_collapses : worker.counters.joint_chart_collapses);
      return Refusal::None;
    }
    if (deferred()) return Refusal::None;
  }
  take_back(mesh, c.edit);
  return first != Refusal::None ? first : Refusal::Orientation;
}

Refusal SurfaceMap::two_chart_placements(const CollapseMesh& mesh, const CollapseMove& m, std::vector<Placement>& moved,
                                         std::vector<int32_t>& sources) const {
  const int32_t a = m.a, b = m.b;
  const bool full = m.t > 0;
  thread_local Chart chart_a, chart_b;  // per thread, as try_collapse's arrays
  if (!build_chart(mesh, b, a, chart_b)) return Refusal::Inverted2D;
  if (full && !build_chart(mesh, a, b, chart_a)) return Refusal::Inverted2D;
  chart_b.vstar = (1.0 - m.t) * chart_b.z[chart_b.ring.index_of(a)];
  if (!fan_oriented(chart_b, 2 * M_PI - 1e-9)) return Refusal::Inverted2D;
  if (full) {
    chart_a.vstar = m.t * chart_a.z[chart_a.ring.index_of(b)];
    if (!fan_oriented(chart_a, 2 * M_PI - 1e-9)) return Refusal::Inverted2D;
  }
  // A half-edge collapse leaves a's own faces as they are: only b's side moves.
  sources = chart_b.ring.faces;
  if (full) sources.insert(sources.end(), chart_a.ring.faces.begin(), chart_a.ring.faces.end());
  return locate_all(mesh, m, full ? &chart_a : nullptr, chart_b, moved);
}

// Every collapsed triangle of a chart keeps its orientation, and the fan around
// V* turns by less than max_turn: below a full turn for the open fan of one
// end's side, exactly one full turn for a closed merged ring.
bool SurfaceMap::fan_oriented(const Chart& c, double max_turn) {
  const int n = int(c.ring.verts.size());
  double swept = 0;
  for (int i : c.kept) {
    const Vec2 &p = c.z[i], &q = c.z[(i + 1) % n];
    if (!(orient2d(c.vstar, p, q) > 0)) return false;
    Vec2 u = p - c.vstar, v = q - c.vstar;
    swept += std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
  }
  return swept < max_turn;
}

void SurfaceMap::commit(CollapseMesh& mesh, Collapse& c) {
  const int32_t a = c.move.a, b = c.move.b;
  c.deleted.clear();
  mesh.collapse(a, b, c.move.target, c.deleted, &c.edit.undo);
  forget_normals(c.edit.old_faces);  // every face of a and b, with their corners before
  if (constraints_.kind(b) == VertexKind::Chain && constraints_.has_edge(a, b))
    constraints_.splice_out(b);  // the chain a-b-c becomes a-c
}

void SurfaceMap::begin_edit(const CollapseMesh& mesh, const std::vector<int32_t>& faces, int32_t removed,
                            Edit& e) const {
  e.old_faces.clear();
  for (int32_t f : faces) e.old_faces.push_back({f, mesh.face(f)});
  e.constraint_before.clear();
  if (removed >= 0) constraints_.snapshot(removed, e.constraint_before);
}

void SurfaceMap::take_back(CollapseMesh& mesh, const Edit& e) {
  mesh.undo(e.undo);
  forget_normals(e.old_faces);
  constraints_.restore(e.constraint_before);
}

bool SurfaceMap::apply_if_oriented(const CollapseMesh& mesh, const Collapse& c, std::vector<Placement>& moved,
                                   PartWork* part) {
  // A collapse changes the faces of V* and of its ring; the faces of a and b
  // before it give up their points.
  thread_local Ring ring;  // kept per thread, as try_collapse's arrays
  thread_local std::vector<int32_t> emptied;
  if (!mesh.ring(c.move.a, ring)) return false;
  ring.verts.push_back(c.move.a);
  emptied = c.sources;
  emptied.insert(emptied.end(), c.deleted.begin(), c.deleted.end());
  if (settle(mesh, moved, ring.verts, emptied, part) != Refusal::None) return false;
  if (points_.origin[c.move.b] >= 0) points_.origin[c.move.b] = -1;
  if (c.move.t > 0 && points_.origin[c.move.a] >= 0) points_.origin[c.move.a] = -1;
  return true;
}

Refusal SurfaceMap::joint_chart_placements(const CollapseMesh& mesh, Collapse& c, std::vector<Placement>& moved,
                                           bool projected) {
  const int32_t a = c.move.a, b = c.move.b;
  const double t = c.move.t;
  Chart star;  // the merged ring around V*, after the collapse
  if (!build_chart(mesh, a, -1, star)) return Refusal::Inverted2D;
  star.vstar = Vec2::Zero();
  // The projected variant: the star seen along its normal, a and b where they
  // really are. It follows the surface where z^a distorts most (cones, saddles).
  Vec3 e1 = Vec3::Zero(), e2 = Vec3::Zero();
  auto project = [&](const Vec3& x) {
    const Vec3 d = x - mesh.position(a);
    return Vec2(d.dot(e1), d.dot(e2));
  };
  if (projected) {
    Vec3 n = Vec3::Zero();
    for (int32_t f : star.ring.faces) {
      const Face& t3 = mesh.face(f);
      n += (mesh.position(t3[1]) - mesh.position(t3[0])).cross(mesh.position(t3[2]) - mesh.position(t3[0]));
    }
    if (!(n.norm() > 0)) return Refusal::Inverted2D;
    n.normalize();
    e1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    e2 = n.cross(e1);
    for (size_t i = 0; i < star.ring.verts.size(); ++i) star.z[i] = project(mesh.position(star.ring.verts[i]));
  }
  if (!fan_oriented(star, 2 * M_PI + 1e-6)) return Refusal::Inverted2D;
  auto ring_z = [&](int32_t v) -> const Vec2* {
    int i = star.ring.index_of(v);
    return i < 0 ? nullptr : &star.z[i];
  };
  // Place the old ends a and b inside, with V* on the segment between them at
  // the collapse ratio t, where they sit best among their old neighbours (the
  // least-squares Tutte position along one direction d: a = -t d, b = (1-t) d).
  Vec2 sum_a = Vec2::Zero(), sum_b = Vec2::Zero();
  int na = 0, nb = 0;
  for (const auto& [f, t3] : c.edit.old_faces)
    for (int32_t w : t3) {
      if (w == a || w == b) continue;
      const Vec2* z = ring_z(w);
      if (!z) return Refusal::Inverted2D;
      if (corner_of(t3, a) >= 0) sum_a += *z, ++na;
      if (corner_of(t3, b) >= 0) sum_b += *z, ++nb;
    }
  Vec2 pa, pb;
  const auto& cb = c.edit.constraint_before.back().second;  // b's constraint neighbours before
  if (projected) {
    pa = project(c.old_a);
    pb = project(mesh.position(b));  // collapse() leaves b's position as it was
  } else if (t == 0 && cb.size() == 2) {
    // b on a chain a-b-n: keep it on the straight chain, at its arc length.
    int32_t n = cb[0] == a ? cb[1] : cb[0];
    const Vec2* zn = ring_z(n);
    if (!zn) return Refusal::Inverted2D;
    double ab = (mesh.position(b) - c.old_a).norm(), bn = (mesh.position(n) - mesh.position(b)).norm();
    pa = Vec2::Zero();
    pb = (ab / (ab + bn)) * *zn;
  } else {
    Vec2 d = ((1 - t) * sum_b - t * sum_a) / (double(na) * t * t + double(nb) * (1 - t) * (1 - t));
    pa = -t * d, pb = (1 - t) * d;
  }
  auto old_position = [&](int32_t v) { return v == a ? pa : v == b ? pb : *ring_z(v); };
  // The old related faces must form a valid triangulation in this chart too.
  for (const auto& [f, t3] : c.edit.old_faces)
    if (!(orient2d(old_position(t3[0]), old_position(t3[1]), old_position(t3[2])) > 0)) return Refusal::Inverted2D;

  auto locate = [&](int32_t point, const Vec2& p) { return locate_in_fan(mesh, star, point, p, moved); };
  if (points_.origin[b] >= 0 && !locate(points_.origin[b], pb)) return Refusal::Unlocated;
  if (t > 0 && points_.origin[a] >= 0 && !locate(points_.origin[a], pa)) return Refusal::Unlocated;
  for (const auto& [f, t3] : c.edit.old_faces) {
    c.sources.push_back(f);
    for (int32_t point : points_.in_face[f]) {
      const Eigen::Vector3d& w = points_.at[point].bary;
      Vec2 p = w[0] * old_position(t3[0]) + w[1] * old_position(t3[1]) + w[2] * old_position(t3[2]);
      if (!locate(point, p)) return Refusal::Unlocated;
    }
  }
  return Refusal::None;
}

bool SurfaceMap::locate_in_fan(const CollapseMesh& mesh, const Chart& chart, int32_t point, const Vec2& p,
                               std::vector<Placement>& out) {
  const int n = int(chart.ring.verts.size());
  double best = -INFINITY;
  Placement placed{point, -1, Eigen::Vector3d::Zero(), -1, chart.centre};
  for (int i : chart.kept) {
    Eigen::Vector3d w;
    if (!barycentric(p, chart.vstar, chart.z[i], chart.z[(i + 1) % n], w)) continue;
    double score = w.minCoeff();
    if (score > best) {
      best = score;
      int32_t f = chart.ring.faces[i];
      int c = corner_of(mesh.face(f), chart.centre);
      placed.face = f;
      placed.bary[c] = w[0], placed.bary[(c + 1) % 3] = w[1], placed.bary[(c + 2) % 3] = w[2];
      // Clearly inside: the fan's triangles do not overlap (fan_oriented), so
      // no other one can hold the point better.
      if (score > kClearlyInside) break;
    }
  }
  if (best < -kLocateTolerance) return false;
  placed.clamped = best < 0;
  placed.bary = placed.bary.cwiseMax(0.0);
  placed.bary /= placed.bary.sum();
  out.push_back(placed);
  return true;
}

Refusal SurfaceMap::locate_all(const CollapseMesh& mesh, const CollapseMove& m, Chart* side_a, Chart& side_b,
                               std::vector<Placement>& out) const {
  const int32_t a = m.a, b = m.b;
  auto locate = [&](int32_t point, const Chart& chart, const Vec2& p) {
    return locate_in_fan(mesh, chart, point, p, out);
  };
  // The removed ends themselves sit at the origin of their own charts.
  if (points_.origin[b] >= 0 && !locate(points_.origin[b], side_b, Vec2::Zero())) return Refusal::Unlocated;
  if (side_a && points_.origin[a] >= 0 && !locate(points_.origin[a], *side_a, Vec2::Zero())) return Refusal::Unlocated;

  const Chart* charts[2] = {side_a, &side_b};
  for (const Chart* chart : charts) {
    if (!chart) continue;
    for (int i = 0; i < int(chart->ring.faces.size()); ++i) {
      const int32_t f = chart->ring.faces[i];
      const Face& t = mesh.face(f);
      const bool shared = corner_of(t, a) >= 0 && corner_of(t, b) >= 0;
      if (shared && chart == &side_b && side_a) continue;  // done with side a
      for (int32_t point : points_.in_face[f]) {
        const Eigen::Vector3d& w = points_.at[point].bary;
        const Chart* use = chart;
        if (shared && side_a) {
          // The split line V*-x of a shared face: the part towards a is a's.
          double wa = w[corner_of(t, a)], wb = w[corner_of(t, b)];
          use = (wa + wb <= 0 || wb <= m.t * (wa + wb)) ? side_a : &side_b;
        }
        const Vec2 at = use == chart ? use->position_at(mesh, i, w) : use->position(mesh, f, w);
        if (!locate(point, *use, at)) return Refusal::Unlocated;
      }
    }
  }
  return Refusal::None;
}

SurfaceMap::Snap SurfaceMap::snap_to_chain(const CollapseMesh& mesh, Placement& p, Worker& w) {
  if (original_kind_[p.point] == VertexKind::Interior) return Snap::NotOnChain;
  const Face& t = mesh.face(p.face);
  int best = -1;
  for (int k = 0; k < 3; ++k)
    if (constraints_.has_edge(t[(k + 1) % 3], t[(k + 2) % 3]) && (best < 0 || p.bary[k] < p.bary[best])) best = k;
  if (best < 0) return Snap::Lost;  // landed in a face that no chain edge bounds
  if (p.bary[best] == 0.0) return Snap::OnChain;
  p.bary[best] = 0.0;
  p.bary /= p.bary.sum();
  ++w.counters.snapped_points;
  return Snap::Snapped;
}

bool SurfaceMap::orientation_kept(const CollapseMesh& mesh, const std::vector<int32_t>& changed,
                                  const std::vector<Placement>& moved, PartWork* part) {
  Worker& w = workers_[part ? part->worker : 0];
  auto& stamp = w.stamp;
  auto& moved_stamp = w.moved_stamp;
  const int32_t now = ++w.stamp_now;  // each original triangle is checked once per collapse
  WorkingBase& base = *w.base;
  base.forget_fans();  // laid out for the mesh before this change
  base.mesh = &mesh;
  base.vertex_home = &vertex_home_;
  base.part = part ? part->part : -1;
  auto oriented = [&](int32_t f) {
    if (stamp[f] == now) return true;
    stamp[f] = now;
    if (part) {  // a part's collapse reads images of its own part only
      const Face t = original_.face(f);
      for (int32_t q : t)
        if (point_home_[q] != part->part) {
          part->deferred = true;
          return false;
        }
    }
    ++w.counters.orientation_checks;
    double area = image_orientation(mesh, f);
    if (std::isnan(area)) ++w.counters.orientation_unplaced;
    if (!(area > kOrientationTolerance)) return false;
    // The exact reading the final map is judged by (fold_check.h), for a
    // watched image (or any, while read_exactly_everywhere) whose corners are
    // in different faces (inside one face it is the test above).
    if (!exact_everywhere_ && (watched_.empty() || !watched_[f])) return true;
    const Face t = original_.face(f);
    const int32_t f0 = points_.at[t[0]].face;
    if (f0 >= 0 && f0 == points_.at[t[1]].face && f0 == points_.at[t[2]].face) return true;
    bool reached = true;
    const double exact = exact_reading(mesh, f, w, reached);
    if (!reached) {  // only a part's collapse has anything out of reach
      if (part) part->deferred = true;
      return false;
    }
    if (exact < -kFoldTolerance) return ++w.counters.exact_refusals, false;
    return true;
  };
  for (size_t i = 0; i < moved.size(); ++i) {
    moved_stamp[moved[i].point] = now;
    w.moved_slot[moved[i].point] = int32_t(i);
  }
  // A triangle whose corners were all in one face, went through one chart and
  // landed in one face was mapped by a composition of orientation-preserving
  // affine maps: it keeps its orientation without being checked.
  auto affinely_mapped = [&](const Face& t) {
    const Placement* p[3];
    for (int c = 0; c < 3; ++c) {
      if (moved_stamp[t[c]] != now) return false;
      p[c] = &moved[w.moved_slot[t[c]]];
    }
    for (int c = 1; c < 3; ++c)
      if (p[c]->from_face != p[0]->from_face || p[c]->chart != p[0]->chart || p[c]->face != p[0]->face) return false;
    return p[0]->from_face >= 0;
  };
  for (const auto& p : moved)
    for (int64_t k = vertex_faces_.begin(p.point); k < vertex_faces_.end(p.point); ++k) {
      const int32_t f = vertex_faces_.around[k];
      if (stamp[f] == now) continue;
      if (affinely_mapped(original_.face(f))) {
        stamp[f] = now;
        continue;
      }
      if (!oriented(f)) return false;
    }
  // An image with no moved corner keeps its 3D corners and faces; only one with
  // a corner at a working vertex whose faces changed sees its reference normal change.
  for (int32_t r : changed)
    if (points_.origin[r] >= 0)
      for (int64_t k = vertex_faces_.begin(points_.origin[r]); k < vertex_faces_.end(points_.origin[r]); ++k)
        if (!oriented(vertex_faces_.around[k])) return false;
  return true;
}

bool SurfaceMap::removal_chart(const CollapseMesh& mesh, int32_t v, Ring& ring, std::vector<Vec2>& z) const {
  Chart chart;
  if (!build_chart(mesh, v, -1, chart)) return false;
  ring = chart.ring;
  z = chart.z;
  return true;
}

Refusal SurfaceMap::try_remove(CollapseMesh& mesh, int32_t v, const std::vector<Face>& fill, double min_normal_cos) {
  if (constraints_.kind(v) == VertexKind::Corner) return Refusal::FeatureRule;
  if (!mesh.can_remove(v, fill)) return Refusal::Topology;
  Ring ring;
  std::vector<Vec2> z;
  if (!removal_chart(mesh, v, ring, z)) return Refusal::Inverted2D;
  // A chain through v (a - v - b) must become the edge (a, b).
  const std::vector<int32_t> chain = constraints_.neighbours(v);
  if (chain.size() == 2 && std::none_of(fill.begin(), fill.end(), [&](const Face& t) {
        return corner_of(t, chain[0]) >= 0 && corner_of(t, chain[1]) >= 0;
      }))
    return Refusal::FeatureRule;
  // In space: no new triangle degenerates or turns against v's star.
  Vec3 star = Vec3::Zero();
  for (int32_t f : ring.faces) {
    const Face& t = mesh.face(f);
    star += area_normal(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]));
  }
  for (const Face& t : fill) {
    const Vec3 &p0 = mesh.position(t[0]), &p1 = mesh.position(t[1]), &p2 = mesh.position(t[2]);
    const Vec3 n = area_normal(p0, p1, p2);
    if (is_sliver(n.norm(), squared_edges(p0, p1, p2))) return Refusal::Flip3D;
    if (n.dot(star) < min_normal_cos * n.norm() * star.norm()) return Refusal::Flip3D;
  }
  // In the chart: the new triangles keep their orientation, and every point
  // of v's faces (and v) lands in one of them.
  auto at = [&](int32_t x) { return x == v ? Vec2(Vec2::Zero()) : z[ring.index_of(x)]; };
  for (const Face& t : fill)
    if (!(orient2d(at(t[0]), at(t[1]), at(t[2])) > 0)) return Refusal::Inverted2D;
  // The old faces too: where z^a opens one face's angle past pi (a sharp cone
  // of low valence) the chart turns that face over, and its points with it.
  for (int32_t f : ring.faces) {
    const Face& t = mesh.face(f);
    if (!(orient2d(at(t[0]), at(t[1]), at(t[2])) > 0)) return Refusal::Inverted2D;
  }
  std::vector<std::array<Vec2, 3>> to;
  std::vector<int32_t> ids;
  for (size_t i = 0; i < fill.size(); ++i) {
    to.push_back({at(fill[i][0]), at(fill[i][1]), at(fill[i][2])});
    ids.push_back(int32_t(i));
  }
  std::vector<Placement> moved;
  if (!locate_ring_points(mesh, v, ring, at, to, ids, moved)) return Refusal::Unlocated;
  // Apply, then check the images in space as for a collapse; take it back if one folds.
  Edit edit;  // v's faces: their slots and corners change
  begin_edit(mesh, ring.faces, v, edit);
  std::vector<int32_t> created, deleted;
  mesh.remove_vertex(v, fill, created, deleted, &edit.undo);
  forget_normals(edit.old_faces);
  if (chain.size() == 2) {
    constraints_.splice_out(v);
  }
  for (auto& p : moved) p.face = created[p.face];  // the new triangle's slot; its corners are fill's order
  const Refusal r = settle(mesh, moved, ring.verts, ring.faces, nullptr);
  if (r != Refusal::None) {
    take_back(mesh, edit);
    return r;
  }
  points_.origin[v] = -1;
  ++workers_[0].counters.removals;
  return Refusal::None;
}

bool SurfaceMap::locate_ring_points(const CollapseMesh& mesh, int32_t v, const Ring& ring,
                                    const std::function<Vec2(int32_t)>& old_at,
                                    const std::vector<std::array<Vec2, 3>>& to, const std::vector<int32_t>& ids,
                                    std::vector<Placement>& moved) const {
  auto locate = [&](int32_t point, const Vec2& p, int32_t from) {
    double best = -INFINITY;
    Placement placed{point, -1, Eigen::Vector3d::Zero(), from, v};
    for (size_t i = 0; i < to.size(); ++i) {
      Eigen::Vector3d w;
      if (!barycentric(p, to[i][0], to[i][1], to[i][2], w)) continue;
      if (w.minCoeff() > best) best = w.minCoeff(), placed.face = ids[i], placed.bary = w;
    }
    if (best < -kLocateTolerance) return false;
    placed.clamped = best < 0;
    placed.bary = placed.bary.cwiseMax(0.0);
    placed.bary /= placed.bary.sum();
    moved.push_back(placed);
    return true;
  };
  if (points_.origin[v] >= 0 && !locate(points_.origin[v], Vec2::Zero(), -1)) return false;
  for (int32_t f : ring.faces) {
    const Face& t = mesh.face(f);
    for (int32_t q : points_.in_face[f]) {
      const Eigen::Vector3d& w = points_.at[q].bary;
      if (!locate(q, w[0] * old_at(t[0]) + w[1] * old_at(t[1]) + w[2] * old_at(t[2]), f)) return false;
    }
  }
  return true;
}

Refusal SurfaceMap::settle(const CollapseMesh& mesh, std::vector<Placement>& moved, const std::vector<int32_t>& changed,
                           const std::vector<int32_t>& emptied, PartWork* part) {
  Worker& worker = workers_[part ? part->worker : 0];
  for (auto& p : moved) {
    const Snap snap = snap_to_chain(mesh, p, worker);
    if (snap == Snap::Lost) return Refusal::Unlocated;  // a feature vertex would leave its chain
    // A snapped or clamped point moved off its affine image: its triangles are checked.
    if (snap == Snap::Snapped || p.clamped) p.from_face = -1;
  }
  thread_local std::vector<PointLocations::Location> before;  // per thread, keeping its capacity
  before.resize(moved.size());
  for (size_t i = 0; i < moved.size(); ++i) {
    PointLocations::Location& at = points_.at[moved[i].point];
    before[i] = at;
    at = {moved[i].face, -1, moved[i].bary};
  }
  if (!orientation_kept(mesh, changed, moved, part)) {
    for (size_t i = 0; i < moved.size(); ++i) points_.at[moved[i].point] = before[i];
    return Refusal::Orientation;
  }
  // The emptied faces lose their points, then every moved point lands anew.
  for (int32_t f : emptied) points_.in_face[f].clear();
  for (const auto& p : moved) points_.in_face[p.face].push_back(p.point);
  return Refusal::None;
}

bool SurfaceMap::relocation_point(const CollapseMesh& mesh, int32_t v, const Ring& ring, const std::vector<Vec2>& z,
                                  const Vec2& c, Vec3& out) const {
  for (int32_t f : ring.faces) {
    const Face& t = mesh.face(f);
    Vec2 q[3];
    for (int k = 0; k < 3; ++k) q[k] = t[k] == v ? Vec2(Vec2::Zero()) : z[ring.index_of(t[k])];
    Eigen::Vector3d w;
    if (!barycentric(c, q[0], q[1], q[2], w) || w.minCoeff() < -kLocateTolerance) continue;
    out = w[0] * mesh.position(t[0]) + w[1] * mesh.position(t[1]) + w[2] * mesh.position(t[2]);
    return true;
  }
  return false;
}

Refusal SurfaceMap::try_relocate(CollapseMesh& mesh, int32_t v, const Vec2& c, double min_normal_cos) {
  if (constraints_.kind(v) != VertexKind::Interior) return Refusal::FeatureRule;
  Ring ring;
  std::vector<Vec2> z;
  if (!removal_chart(mesh, v, ring, z) || !ring.closed) return Refusal::Topology;
  Vec3 P;
  if (!relocation_point(mesh, v, ring, z, c, P)) return Refusal::Unlocated;
  auto at = [&](int32_t x, const Vec2& centre) { return x == v ? centre : z[ring.index_of(x)]; };
  // In the chart the old fan (see try_remove) and the new one keep their
  // orientation; in space no face degenerates or turns past min_normal_cos.
  for (int32_t f : ring.faces) {
    const Face& t = mesh.face(f);
    if (!(orient2d(at(t[0], Vec2::Zero()), at(t[1], Vec2::Zero()), at(t[2], Vec2::Zero())) > 0) ||
        !(orient2d(at(t[0], c), at(t[1], c), at(t[2], c)) > 0))
      return Refusal::Inverted2D;
    auto pos = [&](int32_t x) { return x == v ? P : mesh.position(x); };
    const Vec3 before = area_normal(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]));
    const Vec3 after = area_normal(pos(t[0]), pos(t[1]), pos(t[2]));
    if (is_sliver(after.norm(), squared_edges(pos(t[0]), pos(t[1]), pos(t[2]))) ||
        after.dot(before) < min_normal_cos * after.norm() * before.norm())
      return Refusal::Flip3D;
  }
  std::vector<std::array<Vec2, 3>> to;
  for (int32_t f : ring.faces) {
    const Face& t = mesh.face(f);
    to.push_back({at(t[0], c), at(t[1], c), at(t[2], c)});
  }
  std::vector<Placement> moved;
  if (!locate_ring_points(mesh, v, ring, [&](int32_t x) { return at(x, Vec2::Zero()); }, to, ring.faces, moved))
    return Refusal::Unlocated;
  Edit edit;  // v's faces change shape; no constraint list changes
  begin_edit(mesh, ring.faces, -1, edit);
  mesh.move_vertex(v, P, &edit.undo);
  forget_normals(edit.old_faces);
  std::vector<int32_t> changed = ring.verts;
  changed.push_back(v);
  const Refusal r = settle(mesh, moved, changed, ring.faces, nullptr);
  if (r != Refusal::None) {
    take_back(mesh, edit);  // the cached normals saw v at P
    return r;
  }
  points_.origin[v] = -1;
  ++workers_[0].counters.relocations;
  return Refusal::None;
}

Refusal SurfaceMap::try_flip(CollapseMesh& mesh, int32_t a, int32_t c, double min_normal_cos) {
  if (constraints_.has_edge(a, c)) return Refusal::FeatureRule;
  int32_t two[2];
  if (mesh.shared_faces(a, c, two) != 2) return Refusal::Topology;
  int32_t f = two[0], g = two[1];
  if (mesh.face(f)[(corner_of(mesh.face(f), a) + 1) % 3] != c) std::swap(f, g);
  const int32_t b = mesh.face(f)[(corner_of(mesh.face(f), c) + 1) % 3];
  const int32_t d = mesh.face(g)[(corner_of(mesh.face(g), a) + 1) % 3];
  // The quad flat: a at the origin, c on the x axis, b above, d below.
  const Vec3 &pa = mesh.position(a), &pc = mesh.position(c);
  const Vec3 axis = pc - pa;
  const double length = axis.norm();
  if (!(length > 0)) return Refusal::Inverted2D;
  const Vec3 x = axis / length;
  auto flat = [&](int32_t v, double side) {
    const Vec3 q = mesh.position(v) - pa;
    return Vec2(q.dot(x), side * q.cross(x).norm());
  };
  const Vec2 za(0, 0), zc(length, 0), zb = flat(b, 1.0), zd = flat(d, -1.0);
  auto at = [&](int32_t v) { return v == a ? za : v == c ? zc : v == b ? zb : zd; };
  const Face new_f{a, d, b}, new_g{c, b, d};
  // The quad is convex there (else the new faces overlap), and in space no
  // new face degenerates or turns past min_normal_cos against either old one.
  for (const Face& t : {new_f, new_g}) {
    if (!(orient2d(at(t[0]), at(t[1]), at(t[2])) > 0)) return Refusal::Inverted2D;
    const Vec3 &p0 = mesh.position(t[0]), &p1 = mesh.position(t[1]), &p2 = mesh.position(t[2]);
    const Vec3 n = area_normal(p0, p1, p2);
    if (is_sliver(n.norm(), squared_edges(p0, p1, p2))) return Refusal::Flip3D;
    for (int32_t h : {f, g}) {
      const Face& o = mesh.face(h);
      const Vec3 before = area_normal(mesh.position(o[0]), mesh.position(o[1]), mesh.position(o[2]));
      if (n.dot(before) < min_normal_cos * n.norm() * before.norm()) return Refusal::Flip3D;
    }
  }
  const std::array<std::array<Vec2, 3>, 2> to{{{at(new_f[0]), at(new_f[1]), at(new_f[2])},
                                               {at(new_g[0]), at(new_g[1]), at(new_g[2])}}};
  const std::array<int32_t, 2> slot{f, g};
  std::vector<Placement> moved;
  for (int32_t h : {f, g}) {
    const Face& t = mesh.face(h);
    for (int32_t q : points_.in_face[h]) {
      const Eigen::Vector3d& w = points_.at[q].bary;
      const Vec2 p = w[0] * at(t[0]) + w[1] * at(t[1]) + w[2] * at(t[2]);
      double best = -INFINITY;
      // One flat layout for both faces: chart a, so that a triangle inside
      // one old face that lands inside one new face counts as affinely mapped.
      Placement placed{q, -1, Eigen::Vector3d::Zero(), h, a};
      for (int k = 0; k < 2; ++k) {
        Eigen::Vector3d l;
        if (barycentric(p, to[k][0], to[k][1], to[k][2], l) && l.minCoeff() > best)
          best = l.minCoeff(), placed.face = slot[k], placed.bary = l;
      }
      if (best < -kLocateTolerance) return Refusal::Unlocated;
      placed.clamped = best < 0;
      placed.bary = placed.bary.cwiseMax(0.0);
      placed.bary /= placed.bary.sum();
      moved.push_back(placed);
    }
  }
  Edit edit;  // the two faces change corners; no constraint list changes
  begin_edit(mesh, {f, g}, -1, edit);
  if (!mesh.flip_edge(a, c, &edit.undo)) return Refusal::Topology;  // (b, d) exists, or a low valence
  forget_normals(edit.old_faces);
  const Refusal r = settle(mesh, moved, {a, b, c, d}, {f, g}, nullptr);
  if (r != Refusal::None) {
    take_back(mesh, edit);
    return r;
  }
  ++workers_[0].counters.flips;
  return Refusal::None;
}

namespace {

Vec3 face_normal(const CollapseMesh& mesh, int32_t f) {
  const Face& t = mesh.face(f);
  return area_normal(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]));
}

Vec3 unit(const Vec3& v) {
  const double n = v.norm();
  return n > 0 ? Vec3(v / n) : Vec3::Zero();
}

}  // namespace

// The unit area-weighted normal of a working vertex, cached until a mesh
// change forgets it.
const Vec3& SurfaceMap::vertex_normal(const CollapseMesh& mesh, int32_t v) const {
  if (normal_stamp_[v] != normal_generation_) {
    Vec3 n = Vec3::Zero();
    for (int32_t g : mesh.vertex_faces(v)) n += face_normal(mesh, g);
    normal_cache_[v] = unit(n);
    normal_stamp_[v] = normal_generation_;
  }
  return normal_cache_[v];
}

const Vec3& SurfaceMap::face_unit_normal(const CollapseMesh& mesh, int32_t f) const {
  if (face_normal_stamp_[f] != normal_generation_) {
    face_normal_cache_[f] = unit(face_normal(mesh, f));
    face_normal_stamp_[f] = normal_generation_;
  }
  return face_normal_cache_[f];
}

// A face's normal depends on its corners' positions; a vertex's on its faces'.
// So a change of these faces' corners or shape touches these entries only.
void SurfaceMap::forget_normals(const std::vector<std::pair<int32_t, Face>>& faces) {
  for (const auto& [f, t] : faces) {
    face_normal_stamp_[f] = 0;
    for (int32_t w : t) normal_stamp_[w] = 0;
  }
}

double SurfaceMap::image_orientation(const CollapseMesh& mesh, int64_t of) const {
  // The image's corners as points of the working mesh in space, and the
  // outside there: the sum of the unit normals of the faces holding the
  // corners (for a corner that is a working vertex, of all its faces, area
  // weighted). tests/python/invariants.py computes the same from the arrays.
  // Corners relative to a working vertex under the first one: far from the
  // origin, absolute points would lose the digits a small image is made of.
  const Face tri = original_.face(of);
  const PointLocations::Location* at[3] = {&points_.at[tri[0]], &points_.at[tri[1]], &points_.at[tri[2]]};
  const Vec3 origin = at[0]->face >= 0 ? mesh.position(mesh.face(at[0]->face)[0]) : mesh.position(at[0]->vertex_of);
  Vec3 p[3], reference = Vec3::Zero();
  const int32_t f0 = at[0]->face;
  if (f0 >= 0 && at[1]->face == f0 && at[2]->face == f0) {
    // All corners in one face (a third of the checks): the same sums as
    // below, with the face's corners and normal read once (its first corner
    // is the origin, so its term is exactly zero).
    const Face& t = mesh.face(f0);
    const Vec3 d1 = mesh.position(t[1]) - origin, d2 = mesh.position(t[2]) - origin;
    for (int c = 0; c < 3; ++c) p[c] = at[c]->bary[1] * d1 + at[c]->bary[2] * d2;
    const Vec3& n = face_unit_normal(mesh, f0);
    reference = n + n + n;
  } else {
    for (int c = 0; c < 3; ++c) {
      const int32_t f = at[c]->face;
      if (f >= 0) {
        const Face& t = mesh.face(f);
        const auto& w = at[c]->bary;
        p[c] = w[0] * (mesh.position(t[0]) - origin) + w[1] * (mesh.position(t[1]) - origin) +
               w[2] * (mesh.position(t[2]) - origin);
        reference += face_unit_normal(mesh, f);
      } else {
        const int32_t v = at[c]->vertex_of;
        p[c] = mesh.position(v) - origin;
        reference += vertex_normal(mesh, v);
      }
    }
  }
  const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
  const double longest = std::max({e1.squaredNorm(), e2.squaredNorm(), (p[2] - p[1]).squaredNorm()});
  if (!(longest > 0)) return 0.0;  // all corners at one point: degenerate, not inverted
  const double rlen = reference.norm();
  if (!(rlen > kMinReferenceNormal)) return NAN;
  return e1.cross(e2).dot(reference / rlen) / longest;
}

double SurfaceMap::exact_reading(const CollapseMesh& mesh, int64_t of, Worker& w, bool& reached) const {
  const Face tri = original_.face(of);
  std::array<ImageCorner, 3> c;
  for (int i = 0; i < 3; ++i) {
    const int32_t q = tri[i];
    if (points_.at[q].face >= 0) {
      c[i] = {points_.at[q].face, points_.at[q].bary};
    } else {  // still a working vertex: a corner of any of its faces
      const int32_t v = points_.at[q].vertex_of, f = mesh.vertex_faces(v).front();
      c[i] = {f, Eigen::Vector3d::Zero()};
      c[i].bary[corner_of(mesh.face(f), v)] = 1.0;
    }
  }
  w.base->reached = true;
  FoldLayout layout;
  const double reading = image_reading(*w.base, c, layout, /*only_if_folded=*/true);
  reached = w.base->reached;
  return reading;
}

int64_t SurfaceMap::count_inverted_images(const CollapseMesh& mesh, int64_t& unplaced) const {
  ++normal_generation_;
  int64_t inverted = 0;
  unplaced = 0;
  for (int64_t f = 0; f < original_.num_faces; ++f) {
    double area = image_orientation(mesh, f);
    if (std::isnan(area))
      ++unplaced;
    else if (!(area > kOrientationTolerance))
      ++inverted;  // inverted or degenerate
  }
  return inverted;
}

}  // namespace ecmaps
