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
// Twice the signed chart area below which an original triangle counts as
// inverted; the charts have unit radius, so this is rounding level.
constexpr double kOrientationTolerance = 1e-14;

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
      constraint_(features.constraint_neighbours),
      stamp_(original.num_vertices, 0),
      slot_(original.num_vertices, 0) {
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

Refusal SurfaceMap::try_collapse(CollapseMesh& mesh, const CollapseMove& m) {
  const int32_t a = m.a, b = m.b;
  if (!mesh.can_collapse(a, b)) return Refusal::Topology;
  // A chain collapse b -> a must not close a constraint loop of length < 3.
  if (kind(b) == VertexKind::Chain && is_constraint_edge(a, b)) {
    int32_t c = constraint_[b][0] == a ? constraint_[b][1] : constraint_[b][0];
    if (is_constraint_edge(a, c)) return Refusal::Topology;
  }
  double quality;
  if (!mesh.collapsed_triangles_ok(a, b, m.target, 0.0, quality)) return Refusal::Flip3D;

  const bool full = m.t > 0;
  Chart chart_a, chart_b;
  if (!build_chart(mesh, b, a, chart_b)) return Refusal::Inverted2D;
  if (full && !build_chart(mesh, a, b, chart_a)) return Refusal::Inverted2D;
  // Every collapsed triangle of a chart keeps its orientation, and the fan
  // around V* does not wrap past a full turn.
  auto fan_ok = [](const Chart& c) {
    const int n = int(c.ring.verts.size());
    double swept = 0;
    for (int i : c.kept) {
      const Vec2 &p = c.z[i], &q = c.z[(i + 1) % n];
      if (!(orient2d(c.vstar, p, q) > 0)) return false;
      Vec2 u = p - c.vstar, v = q - c.vstar;
      swept += std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
    }
    return swept < 2 * M_PI - 1e-9;
  };
  chart_b.vstar = (1.0 - m.t) * chart_b.z[chart_b.ring.index_of(a)];
  if (!fan_ok(chart_b)) return Refusal::Inverted2D;
  if (full) {
    chart_a.vstar = m.t * chart_a.z[chart_a.ring.index_of(b)];
    if (!fan_ok(chart_a)) return Refusal::Inverted2D;
  }

  std::vector<Placement> moved;
  Refusal located = locate_all(mesh, m, full ? &chart_a : nullptr, chart_b, moved);
  if (located != Refusal::None) return located;

  // Commit tentatively, then check the original triangles in the star of V*.
  std::vector<int32_t> deleted;
  CollapseMesh::Undo undo;
  std::vector<std::pair<int32_t, std::vector<int32_t>>> constraint_before;
  for (int32_t v : constraint_[b]) constraint_before.push_back({v, constraint_[v]});
  constraint_before.push_back({b, constraint_[b]});
  mesh.collapse(a, b, m.target, deleted, &undo);
  if (kind(b) == VertexKind::Chain) {  // the chain a-b-c becomes a-c
    int32_t c = constraint_[b][0] == a ? constraint_[b][1] : constraint_[b][0];
    std::replace(constraint_[a].begin(), constraint_[a].end(), b, c);
    std::replace(constraint_[c].begin(), constraint_[c].end(), b, a);
    constraint_[b].clear();
  }
  for (auto& p : moved) snap_to_chain(mesh, p);
  if (!orientation_kept(mesh, a, moved)) {
    mesh.undo(undo);
    for (auto& [v, l] : constraint_before) constraint_[v] = l;
    return Refusal::Orientation;
  }

  // Apply: the related faces lose their points, then every point lands anew.
  for (int32_t f : deleted) face_points_[f].clear();
  if (full)
    for (int32_t f : mesh.vertex_faces(a)) face_points_[f].clear();
  for (const auto& [f, t] : undo.faces) face_points_[f].clear();
  for (const auto& p : moved) {
    point_face_[p.point] = p.face;
    point_bary_[p.point] = p.bary;
    face_points_[p.face].push_back(p.point);
    vertex_of_[p.point] = -1;
  }
  if (origin_[b] >= 0) origin_[b] = -1;
  if (full && origin_[a] >= 0) origin_[a] = -1;
  return Refusal::None;
}

Refusal SurfaceMap::locate_all(const CollapseMesh& mesh, const CollapseMove& m, Chart* side_a, Chart& side_b,
                               std::vector<Placement>& out) const {
  const int32_t a = m.a, b = m.b;
  auto locate = [&](int32_t point, const Chart& chart, const Vec2& p) {
    const int n = int(chart.ring.verts.size());
    double best = -INFINITY;
    Placement placed{point, -1, Eigen::Vector3d::Zero()};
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

void SurfaceMap::snap_to_chain(const CollapseMesh& mesh, Placement& p) {
  if (original_kind_[p.point] == VertexKind::Interior) return;
  const Face& t = mesh.face(p.face);
  int best = -1;
  for (int k = 0; k < 3; ++k)
    if (is_constraint_edge(t[(k + 1) % 3], t[(k + 2) % 3]) && (best < 0 || p.bary[k] < p.bary[best])) best = k;
  if (best < 0 || p.bary[best] == 0.0) return;
  p.bary[best] = 0.0;
  p.bary /= p.bary.sum();
  ++snapped_points;
}

bool SurfaceMap::orientation_kept(const CollapseMesh& mesh, int32_t vstar, const std::vector<Placement>& moved) {
  Chart star;
  if (!build_chart(mesh, vstar, -1, star)) return false;
  // stamp_ marks the points moved by this collapse, slot_ says where.
  ++stamp_now_;
  for (size_t i = 0; i < moved.size(); ++i) {
    stamp_[moved[i].point] = stamp_now_;
    slot_[moved[i].point] = int32_t(i);
  }
  auto find_moved = [&](int32_t q) -> const Placement* {
    return stamp_[q] == stamp_now_ ? &moved[slot_[q]] : nullptr;
  };
  auto in_star = [&](int32_t face) {
    return std::find(star.ring.faces.begin(), star.ring.faces.end(), face) != star.ring.faces.end();
  };
  auto chart_position = [&](int32_t q, Vec2& out) {
    if (const Placement* p = find_moved(q)) {
      out = star.position(mesh, p->face, p->bary);
      return true;
    }
    int32_t v = vertex_of_[q];
    if (v >= 0) {
      if (v == vstar) return out = Vec2::Zero(), true;
      int i = star.ring.index_of(v);
      if (i < 0) return false;
      out = star.z[i];
      return true;
    }
    if (!in_star(point_face_[q])) return false;
    out = star.position(mesh, point_face_[q], point_bary_[q]);
    return true;
  };
  for (const auto& p : moved)
    for (int64_t k = vf_start_[p.point]; k < vf_start_[p.point + 1]; ++k) {
      Face t = original_.face(vf_faces_[k]);
      Vec2 z[3];
      bool inside = true;
      for (int c = 0; c < 3 && inside; ++c) inside = chart_position(t[c], z[c]);
      if (!inside) {
        ++orientation_unchecked;
        continue;
      }
      ++orientation_checks;
      if (orient2d(z[0], z[1], z[2]) < -kOrientationTolerance) return false;
    }
  return true;
}

}  // namespace ecmaps
