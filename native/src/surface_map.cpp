// surface_map: the atomic mapping of one collapse (paper §2.3). See surface_map.h.
#include "ecmaps/surface_map.h"

#include <algorithm>
#include <cmath>

#include "ecmaps/flatten.h"

namespace ecmaps {
namespace {

// A point may sit this far outside a collapsed triangle (in barycentric terms,
// rounding only) and still be located in it.
constexpr double kLocateTolerance = 1e-9;
// Signed image area, relative to the longest image edge squared, below which an
// original triangle counts as inverted; exactly collinear images (a triangle
// with two edges on one feature chain) are degenerate, not inverted.
constexpr double kOrientationTolerance = 1e-10;
// Barycentric weights at or below this are treated as zero when deciding which
// working faces hold a parameter point (tests/python/invariants.py agrees).
constexpr double kSupportEpsilon = 1e-12;
// The breadth-first unfolding of the orientation check gives up after this
// many faces: an image spanning more is refused as unplaceable.
constexpr size_t kMaxUnfoldedFaces = 64;
// Which chart an image was last measured in (else: the z^a ring of a vertex).
constexpr int32_t kFaceChart = -1, kUnfoldedChart = -2;

}  // namespace

const char* refusal_name(Refusal r) {
  switch (r) {
    case Refusal::None: return "none";
    case Refusal::Topology: return "topology";
    case Refusal::FeatureRule: return "feature_rule";
    case Refusal::Flip3D: return "flip_3d";
    case Refusal::Inverted2D: return "inverted_2d";
    case Refusal::Unlocated: return "unlocated";
    case Refusal::Orientation: return "orientation";
    default: return "unknown";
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

  Vec2 position(const CollapseMesh& mesh, int32_t face, const Eigen::Vector3d& w) const {
    int i = int(std::find(ring.faces.begin(), ring.faces.end(), face) - ring.faces.begin());
    int c = corner_of(mesh.face(face), centre);
    int n = int(ring.verts.size());
    return w[(c + 1) % 3] * z[i] + w[(c + 2) % 3] * z[(i + 1) % n];
  }
};

SurfaceMap::SurfaceMap(const MeshView& original, const FeatureGraph& features)
    : original_(original),
      original_kind_(features.kind),
      point_face_(original.num_vertices, -1),
      point_bary_(original.num_vertices, Eigen::Vector3d::Zero()),
      vertex_of_(original.num_vertices),
      origin_(original.num_vertices),
      face_points_(original.num_faces),
      spanning_(original.num_faces),
      listed_(original.num_vertices, 0),
      constraint_(features.constraint_neighbours),
      stamp_(original.num_faces, 0),
      chart_of_(original.num_faces, kFaceChart),
      changed_stamp_(original.num_vertices, 0),
      moved_stamp_(original.num_vertices, 0),
      moved_slot_(original.num_vertices, 0) {
  for (int64_t v = 0; v < original.num_vertices; ++v) vertex_of_[v] = origin_[v] = int32_t(v);
  vf_start_.assign(original.num_vertices + 1, 0);
  for (int64_t i = 0; i < 3 * original.num_faces; ++i) ++vf_start_[original.faces[i] + 1];
  for (int64_t v = 0; v < original.num_vertices; ++v) vf_start_[v + 1] += vf_start_[v];
  vf_faces_.resize(3 * original.num_faces);
  std::vector<int64_t> fill(vf_start_.begin(), vf_start_.end() - 1);
  for (int64_t f = 0; f < original.num_faces; ++f)
    for (int k = 0; k < 3; ++k) vf_faces_[fill[original.faces[3 * f + k]]++] = int32_t(f);
}

bool SurfaceMap::is_constraint_edge(int32_t u, int32_t v) const {
  return std::find(constraint_[u].begin(), constraint_[u].end(), v) != constraint_[u].end();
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
  const auto& cn = constraint_[centre];
  if (r.closed && cn.size() == 2) split = {r.index_of(cn[0]), r.index_of(cn[1])};
  std::vector<Vec3> ring_pos(n);
  for (int i = 0; i < n; ++i) ring_pos[i] = mesh.position(r.verts[i]);
  if (!za_flatten(mesh.position(centre), ring_pos, r.closed, split, chart.z)) return false;
  chart.kept.clear();
  const int nf = int(r.faces.size());
  for (int i = 0; i < nf; ++i)
    if (r.verts[i] != other && r.verts[(i + 1) % n] != other) chart.kept.push_back(i);
  return true;
}

Refusal SurfaceMap::try_collapse(CollapseMesh& mesh, const CollapseMove& m, double min_normal_cos) {
  const int32_t a = m.a, b = m.b;
  if (!mesh.can_collapse(a, b)) return Refusal::Topology;
  // A chain collapse b -> a must not close a constraint loop of length < 3.
  if (kind(b) == VertexKind::Chain && is_constraint_edge(a, b)) {
    int32_t c = constraint_[b][0] == a ? constraint_[b][1] : constraint_[b][0];
    if (is_constraint_edge(a, c)) return Refusal::Topology;
  }
  double quality;
  if (!mesh.collapsed_triangles_ok(a, b, m.target, min_normal_cos, quality)) return Refusal::Flip3D;

  // The related faces R_f as they are before the collapse, for the joint chart.
  Collapse c;
  c.move = m;
  for (int32_t end : {a, b})
    for (int32_t f : mesh.vertex_faces(end))
      if (std::none_of(c.old_faces.begin(), c.old_faces.end(), [&](const auto& o) { return o.first == f; }))
        c.old_faces.push_back({f, mesh.face(f)});
  c.old_a = mesh.position(a);

  // Path 1, the paper's: the z^a charts of both ends.
  std::vector<Placement> moved;
  Refusal first = two_chart_placements(mesh, m, moved, c.sources);
  commit(mesh, c);
  if (first == Refusal::None && apply_if_oriented(mesh, c, moved)) {
    ++two_chart_collapses;
    return Refusal::None;
  }
  // Path 2 (DESIGN decision 1): one chart of the merged ring around V*.
  moved.clear();
  c.sources.clear();
  Refusal second = joint_chart_placements(mesh, c, moved);
  if (second == Refusal::None && apply_if_oriented(mesh, c, moved)) {
    ++joint_chart_collapses;
    return Refusal::None;
  }
  rollback(mesh, c);
  return first != Refusal::None ? first : Refusal::Orientation;
}

Refusal SurfaceMap::two_chart_placements(const CollapseMesh& mesh, const CollapseMove& m,
                                         std::vector<Placement>& moved, std::vector<int32_t>& sources) const {
  const int32_t a = m.a, b = m.b;
  const bool full = m.t > 0;
  Chart chart_a, chart_b;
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
  c.constraint_before.clear();
  for (int32_t v : constraint_[b]) c.constraint_before.push_back({v, constraint_[v]});
  c.constraint_before.push_back({b, constraint_[b]});
  c.deleted.clear();
  mesh.collapse(a, b, c.move.target, c.deleted, &c.undo);
  if (constraint_[b].size() == 2 && is_constraint_edge(a, b)) {  // the chain a-b-c becomes a-c
    int32_t n = constraint_[b][0] == a ? constraint_[b][1] : constraint_[b][0];
    std::replace(constraint_[a].begin(), constraint_[a].end(), b, n);
    std::replace(constraint_[n].begin(), constraint_[n].end(), b, a);
    constraint_[b].clear();
  }
}

void SurfaceMap::rollback(CollapseMesh& mesh, const Collapse& c) {
  mesh.undo(c.undo);
  for (const auto& [v, l] : c.constraint_before) constraint_[v] = l;
}

bool SurfaceMap::apply_if_oriented(const CollapseMesh& mesh, const Collapse& c, std::vector<Placement>& moved) {
  struct Before {
    int32_t vertex, face;
    Eigen::Vector3d bary;
  };
  std::vector<Before> before(moved.size());
  for (size_t i = 0; i < moved.size(); ++i) {
    const int32_t q = moved[i].point;
    // A snapped point moved off its affine image: its triangles are checked.
    moved[i].from_face = snap_to_chain(mesh, moved[i]) ? -1 : point_face_[q];
    before[i] = {vertex_of_[q], point_face_[q], point_bary_[q]};
    point_face_[q] = moved[i].face;
    point_bary_[q] = moved[i].bary;
    vertex_of_[q] = -1;
  }
  if (!orientation_kept(mesh, c.move.a, moved)) {
    for (size_t i = 0; i < moved.size(); ++i) {
      const int32_t q = moved[i].point;
      vertex_of_[q] = before[i].vertex, point_face_[q] = before[i].face, point_bary_[q] = before[i].bary;
    }
    return false;
  }
  // The source faces lose their points, then every moved point lands anew.
  for (int32_t f : c.sources) face_points_[f].clear();
  for (int32_t f : c.deleted) face_points_[f].clear();
  for (const auto& p : moved) face_points_[p.face].push_back(p.point);
  refresh_spanning(c, moved);
  if (origin_[c.move.b] >= 0) origin_[c.move.b] = -1;
  if (c.move.t > 0 && origin_[c.move.a] >= 0) origin_[c.move.a] = -1;
  return true;
}

// spanning_[f] lists the points of f that are corners of an original triangle
// not inside f alone: the only points whose triangles can change orientation
// when a neighbouring collapse changes the charts around f. A moved point, and
// every corner of a triangle at a moved point, may have changed status.
void SurfaceMap::refresh_spanning(const Collapse& c, const std::vector<Placement>& moved) {
  for (int32_t f : c.sources) compact_spanning(f);
  for (const auto& p : moved) listed_[p.point] = 0;
  for (const auto& p : moved)
    for (int64_t k = vf_start_[p.point]; k < vf_start_[p.point + 1]; ++k) {
      const Face t = original_.face(vf_faces_[k]);
      const int32_t g = point_face_[t[0]];
      if (g >= 0 && point_face_[t[1]] == g && point_face_[t[2]] == g) continue;
      for (int32_t q : t)
        if (point_face_[q] >= 0 && !listed_[q]) {
          listed_[q] = 1;
          spanning_[point_face_[q]].push_back(q);
        }
    }
}

void SurfaceMap::compact_spanning(int32_t f) {
  auto& l = spanning_[f];
  l.erase(std::remove_if(l.begin(), l.end(), [&](int32_t q) { return point_face_[q] != f; }), l.end());
}

Refusal SurfaceMap::joint_chart_placements(const CollapseMesh& mesh, Collapse& c, std::vector<Placement>& moved) {
  const int32_t a = c.move.a, b = c.move.b;
  const double t = c.move.t;
  Chart star;  // the merged ring around V*, after the collapse
  if (!build_chart(mesh, a, -1, star)) return Refusal::Inverted2D;
  star.vstar = Vec2::Zero();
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
  for (const auto& [f, t3] : c.old_faces)
    for (int32_t w : t3) {
      if (w == a || w == b) continue;
      const Vec2* z = ring_z(w);
      if (!z) return Refusal::Inverted2D;
      if (corner_of(t3, a) >= 0) sum_a += *z, ++na;
      if (corner_of(t3, b) >= 0) sum_b += *z, ++nb;
    }
  Vec2 pa, pb;
  const auto& cb = c.constraint_before.back().second;  // b's constraint neighbours before
  if (t == 0 && cb.size() == 2) {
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
  for (const auto& [f, t3] : c.old_faces)
    if (!(orient2d(old_position(t3[0]), old_position(t3[1]), old_position(t3[2])) > 0)) return Refusal::Inverted2D;

  auto locate = [&](int32_t point, const Vec2& p) { return locate_in_fan(mesh, star, point, p, moved); };
  if (origin_[b] >= 0 && !locate(origin_[b], pb)) return Refusal::Unlocated;
  if (t > 0 && origin_[a] >= 0 && !locate(origin_[a], pa)) return Refusal::Unlocated;
  for (const auto& [f, t3] : c.old_faces) {
    c.sources.push_back(f);
    for (int32_t point : face_points_[f]) {
      const Eigen::Vector3d& w = point_bary_[point];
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
    }
  }
  if (best < -kLocateTolerance) return false;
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
  if (origin_[b] >= 0 && !locate(origin_[b], side_b, Vec2::Zero())) return Refusal::Unlocated;
  if (side_a && origin_[a] >= 0 && !locate(origin_[a], *side_a, Vec2::Zero())) return Refusal::Unlocated;

  const Chart* charts[2] = {side_a, &side_b};
  for (const Chart* chart : charts) {
    if (!chart) continue;
    for (int32_t f : chart->ring.faces) {
      const Face& t = mesh.face(f);
      const bool shared = corner_of(t, a) >= 0 && corner_of(t, b) >= 0;
      if (shared && chart == &side_b && side_a) continue;  // done with side a
      for (int32_t point : face_points_[f]) {
        const Eigen::Vector3d& w = point_bary_[point];
        const Chart* use = chart;
        if (shared && side_a) {
          // The split line V*-x of a shared face: the part towards a is a's.
          double wa = w[corner_of(t, a)], wb = w[corner_of(t, b)];
          use = (wa + wb <= 0 || wb <= m.t * (wa + wb)) ? side_a : &side_b;
        }
        if (!locate(point, *use, use->position(mesh, f, w))) return Refusal::Unlocated;
      }
    }
  }
  return Refusal::None;
}

bool SurfaceMap::snap_to_chain(const CollapseMesh& mesh, Placement& p) {
  if (original_kind_[p.point] == VertexKind::Interior) return false;
  const Face& t = mesh.face(p.face);
  int best = -1;
  for (int k = 0; k < 3; ++k)
    if (is_constraint_edge(t[(k + 1) % 3], t[(k + 2) % 3]) && (best < 0 || p.bary[k] < p.bary[best])) best = k;
  if (best < 0 || p.bary[best] == 0.0) return false;
  p.bary[best] = 0.0;
  p.bary /= p.bary.sum();
  ++snapped_points;
  return true;
}

bool SurfaceMap::orientation_kept(const CollapseMesh& mesh, int32_t vstar, const std::vector<Placement>& moved) {
  forget_vertex_charts();  // the collapse changed the rings around V*
  ++stamp_now_;            // each original triangle is checked once per collapse
  auto oriented = [&](int32_t f) {
    if (stamp_[f] == stamp_now_) return true;
    stamp_[f] = stamp_now_;
    ++orientation_checks;
    double area = image_orientation(mesh, f);
    chart_of_[f] = last_chart_;
    if (std::isnan(area)) ++orientation_unplaced;
    return area >= -kOrientationTolerance;
  };
  // Only a triangle measured in a chart that this collapse changed (the z^a
  // ring of V* or of a ring vertex, or an unfolding) can have changed sign
  // without a moved corner.
  auto chart_changed = [&](int32_t f) {
    const int32_t c = chart_of_[f];
    return c == kUnfoldedChart || (c >= 0 && changed_stamp_[c] == stamp_now_);
  };
  for (size_t i = 0; i < moved.size(); ++i) {
    moved_stamp_[moved[i].point] = stamp_now_;
    moved_slot_[moved[i].point] = int32_t(i);
  }
  // A triangle whose corners were all in one face, went through one chart and
  // landed in one face was mapped by a composition of orientation-preserving
  // affine maps: it keeps its orientation without being checked.
  auto affinely_mapped = [&](const Face& t) {
    const Placement* p[3];
    for (int c = 0; c < 3; ++c) {
      if (moved_stamp_[t[c]] != stamp_now_) return false;
      p[c] = &moved[moved_slot_[t[c]]];
    }
    for (int c = 1; c < 3; ++c)
      if (p[c]->from_face != p[0]->from_face || p[c]->chart != p[0]->chart || p[c]->face != p[0]->face) return false;
    return p[0]->from_face >= 0;
  };
  for (const auto& p : moved)
    for (int64_t k = vf_start_[p.point]; k < vf_start_[p.point + 1]; ++k) {
      if (stamp_[vf_faces_[k]] == stamp_now_) continue;
      if (affinely_mapped(original_.face(vf_faces_[k]))) {
        stamp_[vf_faces_[k]] = stamp_now_;
        continue;
      }
      if (!oriented(vf_faces_[k])) return false;
    }
  // A triangle spanning several faces takes its chart from a vertex 1-ring or
  // an unfolding, which this collapse changes around every ring vertex of V*
  // even where no corner moved: check those too.
  Ring ring;
  if (!mesh.ring(vstar, ring)) return false;
  ring.verts.push_back(vstar);
  for (int32_t r : ring.verts) changed_stamp_[r] = stamp_now_;
  std::vector<int32_t> faces;
  for (int32_t r : ring.verts) {
    if (origin_[r] >= 0)
      for (int64_t k = vf_start_[origin_[r]]; k < vf_start_[origin_[r] + 1]; ++k)
        if (chart_changed(vf_faces_[k]) && !oriented(vf_faces_[k])) return false;
    for (int32_t f : mesh.vertex_faces(r)) faces.push_back(f);
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  for (int32_t f : faces)
    for (int32_t q : spanning_[f]) {
      if (point_face_[q] != f) continue;  // moved away since; dropped by refresh_spanning
      for (int64_t k = vf_start_[q]; k < vf_start_[q + 1]; ++k) {
        const Face t = original_.face(vf_faces_[k]);
        const int32_t g = point_face_[t[0]];
        if (g >= 0 && point_face_[t[1]] == g && point_face_[t[2]] == g) continue;  // inside one face
        if (chart_changed(vf_faces_[k]) && !oriented(vf_faces_[k])) return false;
      }
    }
  return true;
}

namespace {

// A parameter point as the working vertices that carry weight (the support).
struct Support {
  int n = 0;
  int32_t v[3];
  double w[3];
  bool contains(int32_t x) const { return v[0] == x || (n > 1 && v[1] == x) || (n > 2 && v[2] == x); }
};

bool face_holds(const Face& t, const Support& s) {
  for (int i = 0; i < s.n; ++i)
    if (corner_of(t, s.v[i]) < 0) return false;
  return true;
}

double relative_area(const Vec2 z[3]) {
  double longest = std::max({(z[1] - z[0]).squaredNorm(), (z[2] - z[1]).squaredNorm(), (z[0] - z[2]).squaredNorm()});
  return longest > 0 ? orient2d(z[0], z[1], z[2]) / longest : 0.0;
}

// The face in its own plane: corner 0 at the origin, corner 1 on +X.
void face_frame(const CollapseMesh& mesh, const Face& t, Vec2 out[3]) {
  const Vec3 &a = mesh.position(t[0]), &b = mesh.position(t[1]), &c = mesh.position(t[2]);
  Vec3 e1 = b - a, e2 = c - a;
  Vec3 x = e1.normalized();
  Vec3 y = e1.cross(e2).cross(e1).normalized();
  out[0] = Vec2::Zero(), out[1] = Vec2(e1.dot(x), 0.0), out[2] = Vec2(e2.dot(x), e2.dot(y));
}

}  // namespace

double SurfaceMap::image_orientation(const CollapseMesh& mesh, int64_t of) const {
  const Face tri = original_.face(of);
  last_chart_ = kFaceChart;
  // The common cases first: one working face holds all three corners, each
  // either a point in that face or one of its vertices.
  int32_t g = -1;
  for (int c = 0; c < 3 && g < 0; ++c) g = point_face_[tri[c]];
  if (g >= 0) {
    const Face& t = mesh.face(g);
    bool one_face = true;
    for (int c = 0; c < 3 && one_face; ++c)
      one_face = point_face_[tri[c]] == g || (point_face_[tri[c]] < 0 && corner_of(t, vertex_of_[tri[c]]) >= 0);
    if (one_face) {
      Vec2 frame[3], z[3];
      face_frame(mesh, t, frame);
      for (int c = 0; c < 3; ++c) {
        if (point_face_[tri[c]] == g) {
          const auto& w = point_bary_[tri[c]];
          z[c] = w[0] * frame[0] + w[1] * frame[1] + w[2] * frame[2];
        } else {
          z[c] = frame[corner_of(t, vertex_of_[tri[c]])];
        }
      }
      return relative_area(z);
    }
  }
  // Three working vertices that still form a face: the face itself.
  const int32_t v0 = vertex_of_[tri[0]], v1 = vertex_of_[tri[1]], v2 = vertex_of_[tri[2]];
  if (v0 >= 0 && v1 >= 0 && v2 >= 0)
    for (int32_t f : mesh.vertex_faces(v0)) {
      const Face& t = mesh.face(f);
      int c = corner_of(t, v0);
      if (t[(c + 1) % 3] == v1 && t[(c + 2) % 3] == v2) {
        Vec2 z[3];
        face_frame(mesh, t, z);
        const Vec2 ordered[3] = {z[c], z[(c + 1) % 3], z[(c + 2) % 3]};
        return relative_area(ordered);
      }
    }
  Support s[3];
  for (int c = 0; c < 3; ++c) {
    const int32_t q = tri[c];
    if (vertex_of_[q] >= 0) {
      s[c].n = 1, s[c].v[0] = vertex_of_[q], s[c].w[0] = 1.0;
      continue;
    }
    const Face& t = mesh.face(point_face_[q]);
    for (int k = 0; k < 3; ++k)
      if (point_bary_[q][k] > kSupportEpsilon) s[c].v[s[c].n] = t[k], s[c].w[s[c].n++] = point_bary_[q][k];
  }
  // Candidate faces of each corner: the working faces containing its support.
  auto& cand = scratch_.cand;
  for (int c = 0; c < 3; ++c) {
    cand[c].clear();
    for (int32_t f : mesh.vertex_faces(s[c].v[0]))
      if (face_holds(mesh.face(f), s[c])) cand[c].push_back(f);
    std::sort(cand[c].begin(), cand[c].end());
  }
  auto has = [](const std::vector<int32_t>& l, int32_t f) { return std::binary_search(l.begin(), l.end(), f); };
  auto place = [&](auto&& position) {
    Vec2 z[3];
    for (int c = 0; c < 3; ++c) {
      z[c] = Vec2::Zero();
      for (int i = 0; i < s[c].n; ++i) {
        Vec2 p;
        if (!position(s[c].v[i], p)) return double(NAN);
        z[c] += s[c].w[i] * p;
      }
    }
    return relative_area(z);
  };
  // 1. One face holds every corner: the face's own plane.
  for (int32_t f : cand[0])
    if (has(cand[1], f) && has(cand[2], f)) {
      const Face& t = mesh.face(f);
      Vec2 z[3];
      face_frame(mesh, t, z);
      return place([&](int32_t v, Vec2& p) { return p = z[corner_of(t, v)], true; });
    }
  // 2. The z^a 1-ring of the smallest vertex that every corner's faces share.
  auto& verts = scratch_.verts;
  for (int c = 0; c < 3; ++c) {
    verts[c].clear();
    for (int32_t f : cand[c])
      for (int32_t w : mesh.face(f)) verts[c].push_back(w);
    std::sort(verts[c].begin(), verts[c].end());
    verts[c].erase(std::unique(verts[c].begin(), verts[c].end()), verts[c].end());
  }
  for (int32_t w : verts[0]) {
    if (!has(verts[1], w) || !has(verts[2], w)) continue;
    const VertexChart* chart = vertex_chart(mesh, w);
    if (!chart) break;
    last_chart_ = w;
    return place([&](int32_t v, Vec2& p) {
      if (v == w) return p = Vec2::Zero(), true;
      int i = chart->ring.index_of(v);
      if (i < 0) return false;
      p = chart->z[i];
      return true;
    });
  }
  // 3. Unfold faces breadth-first across edges from corner 0's first face until
  //    every corner's face is reached (each corner in its first face reached).
  last_chart_ = kUnfoldedChart;
  auto& unfolded = scratch_.unfolded;
  unfolded.clear();
  unfolded.push_back({cand[0].front(), {}});
  face_frame(mesh, mesh.face(cand[0].front()), unfolded[0].z);
  int reached[3] = {-1, -1, -1};
  for (size_t head = 0; head < unfolded.size() && unfolded.size() <= kMaxUnfoldedFaces; ++head) {
    const Unfolded cur = unfolded[head];
    const Face& t = mesh.face(cur.face);
    bool all = true;
    for (int c = 0; c < 3; ++c) {
      if (reached[c] < 0 && has(cand[c], cur.face)) reached[c] = int(head);
      all &= reached[c] >= 0;
    }
    if (all) break;
    for (int k = 0; k < 3; ++k) {
      const int32_t u = t[k], v = t[(k + 1) % 3];
      int32_t g = -1;
      for (int32_t h : mesh.vertex_faces(u))
        if (h != cur.face && corner_of(mesh.face(h), v) >= 0) g = h;
      if (g < 0) continue;
      bool seen = false;
      for (const auto& x : unfolded) seen |= x.face == g;
      if (seen) continue;
      // g traverses the edge as (v, u): its far vertex lands on the far side.
      const Face& tg = mesh.face(g);
      const int far = 3 - corner_of(tg, u) - corner_of(tg, v);
      const Vec2 pu = cur.z[k], pv = cur.z[(k + 1) % 3];
      const double d = (pv - pu).norm();
      const double lu = (mesh.position(tg[far]) - mesh.position(u)).norm();
      const double lv = (mesh.position(tg[far]) - mesh.position(v)).norm();
      const double along = (lu * lu - lv * lv + d * d) / (2 * d);
      const double height = std::sqrt(std::max(lu * lu - along * along, 0.0));
      const Vec2 ex = (pv - pu) / d, ey(-ex.y(), ex.x());
      Unfolded next{g, {}};
      next.z[corner_of(tg, u)] = pu, next.z[corner_of(tg, v)] = pv;
      next.z[far] = pu + along * ex - height * ey;
      unfolded.push_back(next);
    }
  }
  if (reached[0] < 0 || reached[1] < 0 || reached[2] < 0) return NAN;
  Vec2 z[3];
  for (int c = 0; c < 3; ++c) {
    const Unfolded& u = unfolded[reached[c]];
    z[c] = Vec2::Zero();
    for (int i = 0; i < s[c].n; ++i) z[c] += s[c].w[i] * u.z[corner_of(mesh.face(u.face), s[c].v[i])];
  }
  return relative_area(z);
}

const SurfaceMap::VertexChart* SurfaceMap::vertex_chart(const CollapseMesh& mesh, int32_t w) const {
  if (chart_stamp_.size() < size_t(mesh.num_vertices())) {
    chart_stamp_.assign(mesh.num_vertices(), 0);
    chart_slot_.assign(mesh.num_vertices(), 0);
  }
  if (chart_stamp_[w] == chart_generation_) return &chart_cache_[chart_slot_[w]];
  VertexChart chart;
  if (!mesh.ring(w, chart.ring)) return nullptr;
  std::vector<Vec3> ring_pos;
  for (int32_t r : chart.ring.verts) ring_pos.push_back(mesh.position(r));
  if (!za_flatten(mesh.position(w), ring_pos, chart.ring.closed, {-1, -1}, chart.z)) return nullptr;
  chart_stamp_[w] = chart_generation_;
  chart_slot_[w] = int32_t(chart_cache_.size());
  chart_cache_.push_back(std::move(chart));
  return &chart_cache_.back();
}

void SurfaceMap::forget_vertex_charts() const {
  ++chart_generation_;
  chart_cache_.clear();
}

int64_t SurfaceMap::count_inverted_images(const CollapseMesh& mesh, int64_t& unplaced) const {
  forget_vertex_charts();
  int64_t inverted = 0;
  unplaced = 0;
  for (int64_t f = 0; f < original_.num_faces; ++f) {
    double area = image_orientation(mesh, f);
    if (std::isnan(area)) ++unplaced;
    else if (area < -kOrientationTolerance) ++inverted;
  }
  return inverted;
}

}  // namespace ecmaps
