// overlay: the original triangles cut along the base edges into pieces laid
// out in one chart each (paper §3 step 1; issue #15). See overlay.h.
#include "ecmaps/overlay.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "ecmaps/base_charts.h"
#include "ecmaps/edge_classification.h"
#include "ecmaps/flatten.h"
#include "ecmaps/threads.h"

namespace ecmaps {
namespace {

// A piece turned over by less than this share of the polygon's squared size
// is a corner sitting on a base edge (two polygon points that coincide), not
// a fold; one of less area than kFlatPiece is not stored.
constexpr double kTurnSlack = 1e-12;
constexpr double kFlatPiece = 1e-14;
// The farthest (as a share of its base edge) a cross point is moved to put
// the cross points of a base edge in the triangles' order.
constexpr double kReorderReach = 0.01;
// A piece flat in the chart may be no larger than this on the triangle (in
// barycentric area, the triangle's being 1/2).
constexpr double kFlatOnTriangle = 1e-9;
// A cross point this close to an end of its edge (in the edge's parameter) is
// at that end.
constexpr double kAtCorner = 1e-9;
// A fan's centre on the original triangle keeps at least this barycentric
// weight on every corner: inside it, so that no piece is flat there.
constexpr double kInsideTriangle = 0.02;

// A point of a triangle's polygon: where it lies on the base, and where on
// the original triangle (barycentrics in the triangle's corner order).
struct PolygonPoint {
  int32_t face = -1;     // a corner: its base face and barycentrics
  const double* w = nullptr;
  int32_t bu = -1, bv = -1;  // a cross point: the base edge and the position from bu
  double s = 0;
  Eigen::Vector3d bary;
};

class Builder {
 public:
  Builder(const ForwardMap& m, const BaseCharts& charts, const EdgeClassification& ec)
      : m_(m), charts_(charts), ec_(ec), cross_start_(ec.edges.size() + 1, 0) {
    for (const CrossPoint& c : ec.cross_points) ++cross_start_[size_t(c.edge) + 1];
    for (size_t e = 1; e < cross_start_.size(); ++e) cross_start_[e] += cross_start_[e - 1];
    s_.reserve(ec.cross_points.size());
    for (const CrossPoint& c : ec.cross_points) s_.push_back(c.s);
    order_along_base_edges();
  }

  int64_t reordered() const { return reordered_; }

  // The index of original edge (a, b) in ec_.edges, or -1.
  int64_t edge_index(int32_t a, int32_t b) const {
    const std::array<int32_t, 2> key{std::min(a, b), std::max(a, b)};
    const auto it = std::lower_bound(ec_.edges.begin(), ec_.edges.end(), key);
    return it != ec_.edges.end() && *it == key ? int64_t(it - ec_.edges.begin()) : -1;
  }

  // The cross points on one base edge, put in the order the original
  // triangles pass it. Each edge's crossings are taken in its own unfolding
  // or chart (edge_classification.h), so two edges from one original vertex
  // may cross a base edge in the wrong order, which turns that triangle's
  // polygon over. Walking the base edge goes from triangle to triangle: the
  // two cross points of a triangle are neighbours along it. Where the cross
  // points of a base edge form one such chain, their positions (the same
  // values) are given out in the chain's order; else they stay.
  void order_along_base_edges() {
    const int64_t nf = m_.original.num_faces;
    std::vector<std::array<int32_t, 2>> triangles_of(ec_.edges.size(), {-1, -1});
    for (int64_t t = 0; t < nf; ++t)
      for (int k = 0; k < 3; ++k) {
        const int64_t e = edge_index(m_.original.faces[3 * t + k], m_.original.faces[3 * t + (k + 1) % 3]);
        if (e < 0) continue;
        auto& two = triangles_of[size_t(e)];
        (two[0] < 0 ? two[0] : two[1]) = int32_t(t);
      }
    std::vector<int64_t> order(ec_.cross_points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = int64_t(i);
    auto key = [&](int64_t i) { return std::make_pair(ec_.cross_points[i].base_u, ec_.cross_points[i].base_v); };
    std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return key(a) != key(b) ? key(a) < key(b) : a < b; });
    std::vector<int64_t> group, path;
    std::vector<std::array<int64_t, 2>> links;
    for (size_t lo = 0, hi; lo < order.size(); lo = hi) {
      for (hi = lo + 1; hi < order.size() && key(order[hi]) == key(order[lo]);) ++hi;
      if (hi - lo < 2) continue;
      group.assign(order.begin() + lo, order.begin() + hi);
      // Cross point of each edge on this base edge (an edge crossing it twice: leave it).
      std::unordered_map<int64_t, int> at;
      bool simple = true;
      for (size_t g = 0; g < group.size() && simple; ++g)
        simple = at.emplace(ec_.cross_points[group[g]].edge, int(g)).second;
      if (!simple) continue;
      // Links: a triangle with two edges crossing here joins their cross points.
      links.assign(group.size(), {-1, -1});
      std::vector<int32_t> seen;
      for (size_t g = 0; g < group.size() && simple; ++g)
        for (int32_t t : triangles_of[size_t(ec_.cross_points[group[g]].edge)]) {
          if (t < 0 || std::find(seen.begin(), seen.end(), t) != seen.end()) continue;
          seen.push_back(t);
          int found[3], n = 0;
          for (int k = 0; k < 3; ++k) {
            const auto it = at.find(edge_index(m_.original.faces[3 * int64_t(t) + k], m_.original.faces[3 * int64_t(t) + (k + 1) % 3]));
            if (it != at.end()) found[n++] = it->second;
          }
          if (n == 3) simple = false;
          if (n != 2) continue;
          for (int q = 0; q < 2 && simple; ++q) {
            auto& l = links[size_t(found[q])];
            if (l[0] < 0) l[0] = found[1 - q];
            else if (l[1] < 0) l[1] = found[1 - q];
            else simple = false;
          }
        }
      if (!simple) continue;
      // One chain through them all: walk it from an end.
      int64_t end = -1;
      for (size_t g = 0; g < group.size(); ++g)
        if (links[g][1] < 0) end = int64_t(g);
      if (end < 0) continue;  // a cycle
      path.clear();
      for (int64_t prev = -1, cur = end; cur >= 0 && path.size() <= group.size();) {
        path.push_back(cur);
        const int64_t next = links[size_t(cur)][0] != prev ? links[size_t(cur)][0] : links[size_t(cur)][1];
        prev = cur, cur = next;
      }
      if (path.size() != group.size()) continue;
      if (s_[group[path.front()]] > s_[group[path.back()]]) std::reverse(path.begin(), path.end());
      std::vector<double> values;
      for (int64_t g : group) values.push_back(s_[g]);
      std::sort(values.begin(), values.end());
      // Only small disorders are mended: a cross point moved far along its
      // base edge stretches the pieces beside it more than the overlap it
      // removes is worth.
      double moved = 0;
      for (size_t q = 0; q < path.size(); ++q) moved = std::max(moved, std::abs(s_[group[path[q]]] - values[q]));
      if (moved > kReorderReach) continue;
      for (size_t q = 0; q < path.size(); ++q) {
        double& s = s_[group[path[q]]];
        if (s != values[q]) ++reordered_;
        s = values[q];
      }
    }
  }

  // Triangle t's polygon and the base faces it passes through; false when an
  // edge has no cross sequence (its polyline is unknown to both its triangles).
  bool polygon(int64_t t, std::vector<PolygonPoint>& out, std::vector<int32_t>& faces) const {
    out.clear();
    faces.clear();
    const int32_t* tv = m_.original.faces + 3 * t;
    for (int k = 0; k < 3; ++k) {
      const int32_t a = tv[k], b = tv[(k + 1) % 3];
      PolygonPoint corner;
      corner.face = m_.vertex_face[a];
      corner.w = m_.vertex_bary + 3 * a;
      corner.bary = Eigen::Vector3d::Zero();
      corner.bary[k] = 1.0;
      out.push_back(corner);
      faces.push_back(corner.face);
      const int64_t found = edge_index(a, b);
      if (found < 0) return false;
      const size_t e = size_t(found);
      if (ec_.cases[e] == CrossCase::Failed) return false;
      for (int64_t i = ec_.sequence_start[e]; i < ec_.sequence_start[e + 1]; ++i) faces.push_back(ec_.sequence_faces[i]);
      // The edge's cross points run from its first vertex (the smaller id).
      const bool forward = a < b;
      const int64_t lo = cross_start_[e], hi = cross_start_[e + 1];
      for (int64_t i = 0; i < hi - lo; ++i) {
        const CrossPoint& c = ec_.cross_points[forward ? lo + i : hi - 1 - i];
        const double along = forward ? c.t_exact : 1.0 - c.t_exact;  // from a
        // A cross point at an end of the edge is that corner (which lies on
        // the base edge): the corner stands for it.
        if (along <= kAtCorner || along >= 1.0 - kAtCorner) continue;
        PolygonPoint x;
        x.bu = c.base_u, x.bv = c.base_v, x.s = s_[size_t(&c - ec_.cross_points.data())];
        x.bary = Eigen::Vector3d::Zero();
        x.bary[k] = 1.0 - along, x.bary[(k + 1) % 3] = along;
        out.push_back(x);
      }
    }
    return true;
  }

  // Chart position of base vertex v in c's chart, or false outside its star.
  bool vertex_in_chart(int32_t c, int32_t v, Vec2& z) const {
    if (v == c) return z = Vec2::Zero(), true;
    const BaseChart& chart = charts_.chart(c);
    const int i = chart.ring.index_of(v);
    if (i < 0) return false;
    z = chart.z[size_t(i)];
    return true;
  }

  // The polygon in c's chart, if every base face it passes through lies
  // around c or just outside its ring (BaseChart::outer_faces), and each
  // cross point on a base edge of the ring's faces.
  bool in_chart(int32_t c, bool outer, const std::vector<PolygonPoint>& poly, const std::vector<int32_t>& faces,
                std::vector<Vec2>& z) const {
    const BaseChart& chart = charts_.chart(c);
    if (!chart.flattened) return false;
    for (int32_t f : faces) {
      if (f < 0) return false;
      if (corner_of(charts_.face(f), c) >= 0) continue;
      const auto it = std::find(chart.outer_faces.begin(), chart.outer_faces.end(), f);
      if (!outer || it == chart.outer_faces.end() || !chart.outer_unfolded[size_t(it - chart.outer_faces.begin())])
        return false;
    }
    z.clear();
    for (const PolygonPoint& p : poly) {
      if (p.face >= 0) {
        Vec2 q;
        if (!chart.position(p.face, p.w, q)) return false;
        z.push_back(q);
        continue;
      }
      Vec2 a, b;
      if (!vertex_in_chart(c, p.bu, a) || !vertex_in_chart(c, p.bv, b)) return false;
      z.push_back((1.0 - p.s) * a + p.s * b);
    }
    return true;
  }

  const ForwardMap& m_;
  const BaseCharts& charts_;
  const EdgeClassification& ec_;
  std::vector<int64_t> cross_start_;  // cross points of edge e: [cross_start_[e], cross_start_[e + 1])
  std::vector<double> s_;             // each cross point's position on its base edge, in the chain's order
  int64_t reordered_ = 0;
};

// The fan of z from centre (cz, cb), if none of its pieces turns over.
bool fan(const std::vector<Vec2>& z, const std::vector<PolygonPoint>& poly, const Vec2& cz,
         const Eigen::Vector3d& cb, int32_t t, int32_t chart, std::vector<OverlayPiece>& out) {
  double scale = 0;
  for (const Vec2& p : z) scale = std::max(scale, (p - cz).squaredNorm());
  if (!(scale > 0)) return false;
  const size_t n = z.size(), first = out.size();
  double angle = 0;  // the fan's angle at the centre: 2 pi once round
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    const double turn = orient2d(cz, z[i], z[j]);
    angle += std::atan2(turn, (z[i] - cz).dot(z[j] - cz));
    if (turn < -kTurnSlack * scale) {
      out.resize(first);
      return false;
    }
    if (turn > kFlatPiece * scale) {
      out.push_back({t, chart, {cz, z[i], z[j]}, {cb, poly[i].bary, poly[j].bary}});
      continue;
    }
    // Flat in the chart: a part of the triangle that no parameter point
    // would reach (an edge through a base vertex, its cross points there at
    // one point of the base), unless it is flat on the triangle too.
    const Eigen::Vector3d e1 = poly[i].bary - cb, e2 = poly[j].bary - cb;
    if (std::abs(e1[1] * e2[2] - e1[2] * e2[1]) > kFlatOnTriangle) {
      out.resize(first);
      return false;
    }
  }
  if (std::abs(angle - 2 * M_PI) > 1e-6) {  // wound round more than once: the polygon crosses itself
    out.resize(first);
    return false;
  }
  return out.size() > first;
}

// Where the fan from (cz, cb) puts chart point p on the original triangle.
bool locate_in_fan(const std::vector<OverlayPiece>& pieces, size_t first, const Vec2& p, Eigen::Vector3d& bary) {
  double best = -INFINITY;
  for (size_t i = first; i < pieces.size(); ++i) {
    Eigen::Vector3d l;
    if (!barycentric(p, pieces[i].z[0], pieces[i].z[1], pieces[i].z[2], l) || !(l.minCoeff() > best)) continue;
    best = l.minCoeff();
    bary = l[0] * pieces[i].bary[0] + l[1] * pieces[i].bary[1] + l[2] * pieces[i].bary[2];
  }
  return best >= -1e-9;
}

// Whether the closed polygon z winds once around the origin (which it does
// not pass through).
bool winds_around_origin(const std::vector<Vec2>& z) {
  double scale = 0;
  for (const Vec2& p : z) scale = std::max(scale, p.squaredNorm());
  double turn = 0;
  for (size_t i = 0; i < z.size(); ++i) {
    const Vec2 &a = z[i], &b = z[(i + 1) % z.size()];
    if (a.squaredNorm() <= 1e-24 * scale) return false;
    turn += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  }
  return turn > M_PI;
}

// Whether every edge of polygon z (counter-clockwise) has c on its left.
bool sees_every_edge(const std::vector<Vec2>& z, const Vec2& c) {
  double scale = 0;
  for (const Vec2& p : z) scale = std::max(scale, (p - c).squaredNorm());
  for (size_t i = 0; i < z.size(); ++i) {
    const Vec2 &a = z[i], &b = z[(i + 1) % z.size()];
    if ((b - a).squaredNorm() <= 1e-24 * scale) continue;
    if (!(orient2d(c, a, b) > kFlatPiece * scale)) return false;
  }
  return true;
}

// A point inside the kernel of polygon z (counter-clockwise): the centroid
// of the region from which every edge is seen from its left, by clipping the
// polygon's box by each edge's half-plane. False when that region has no area
// (the polygon is not star-shaped, or turns over).
bool kernel_centre(const std::vector<Vec2>& z, Vec2& centre) {
  Vec2 lo = z[0], hi = z[0];
  for (const Vec2& p : z) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::vector<Vec2> region = {lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())}, next;
  const double scale = (hi - lo).squaredNorm();
  for (size_t i = 0; i < z.size() && !region.empty(); ++i) {
    const Vec2 &a = z[i], &b = z[(i + 1) % z.size()];
    if ((b - a).squaredNorm() <= 1e-24 * scale) continue;  // a corner on a base edge: two equal points
    next.clear();
    for (size_t k = 0; k < region.size(); ++k) {
      const Vec2 &p = region[k], &q = region[(k + 1) % region.size()];
      const double sp = orient2d(a, b, p), sq = orient2d(a, b, q);
      if (sp >= 0) next.push_back(p);
      if ((sp >= 0) != (sq >= 0)) next.push_back(p + (sp / (sp - sq)) * (q - p));
    }
    region.swap(next);
  }
  if (region.size() < 3) return false;
  double area = 0;
  Vec2 sum = Vec2::Zero();
  for (size_t k = 0; k < region.size(); ++k) {
    const Vec2 &p = region[k], &q = region[(k + 1) % region.size()];
    const double c = p.x() * q.y() - p.y() * q.x();
    area += c, sum += c * (p + q);
  }
  if (!(area > 1e-12 * scale)) return false;
  centre = sum / (3.0 * area);
  return true;
}

// What laying out one original triangle gave.
enum class Laid : uint8_t { Skipped, Flat, LaidOut, NotLaidOut };
struct Layout {
  Laid laid = Laid::Skipped;
  int32_t chart = Overlay::kNotLaidOut;
  int32_t holds = -1;  // the base vertex it winds around (its fan turns about it), or -1
  Eigen::Vector3d at;  // ... and where on the triangle that vertex lies
};

// Original triangle t as a fan of pieces (appended to `pieces`) in the first
// chart that holds it. `held(c)`: base vertex c already lies in an earlier
// triangle (only one may hold it).
template <typename Held>
Layout lay_out(const ForwardMap& m, const BaseCharts& charts, const Builder& builder, int64_t t, Held held,
               std::vector<PolygonPoint>& poly, std::vector<int32_t>& faces, std::vector<Vec2>& z,
               std::vector<int32_t>& candidates, std::vector<OverlayPiece>& pieces) {
  Layout out;
  const int32_t* tv = m.original.faces + 3 * t;
  const int32_t f0 = m.vertex_face[tv[0]];
  if (f0 < 0 || m.vertex_face[tv[1]] < 0 || m.vertex_face[tv[2]] < 0) return out;
  if (m.vertex_face[tv[1]] == f0 && m.vertex_face[tv[2]] == f0) {
    out.laid = Laid::Flat;
    out.chart = Overlay::kFlat;
    return out;
  }
  out.laid = Laid::NotLaidOut;
  if (!builder.polygon(t, poly, faces)) return out;
  // The charts that can hold it: the corners of the faces it passes
  // through, by id (a chart that holds them all is one of them).
  candidates.clear();
  for (int32_t f : faces)
    if (f >= 0) candidates.insert(candidates.end(), charts.face(f).begin(), charts.face(f).end());
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  // A chart whose ring holds it all first; else one reaching past its ring.
  for (int pass = 0; pass < 2; ++pass)
    for (int32_t c : candidates) {
      if (!builder.in_chart(c, pass == 1, poly, faces, z)) continue;
      // The fan's centre, and its point on the triangle: the corners'
      // centroid where the polygon is star-shaped from there, else the centre
      // of the polygon's kernel; on the triangle, where the straight chart
      // triangle through the corners has it (kept inside). The pieces then
      // follow the straight triangle, which the fold check read, except
      // where the cross points move its sides.
      Vec2 corner_z[3];
      for (size_t i = 0, k = 0; i < poly.size(); ++i)
        if (poly[i].face >= 0) corner_z[k++] = z[i];
      Vec2 centre = (corner_z[0] + corner_z[1] + corner_z[2]) / 3.0;
      if (!sees_every_edge(z, centre) && !kernel_centre(z, centre)) continue;
      Eigen::Vector3d centre_bary;
      if (!barycentric(centre, corner_z[0], corner_z[1], corner_z[2], centre_bary)) continue;
      centre_bary = centre_bary.cwiseMax(kInsideTriangle);
      centre_bary /= centre_bary.sum();
      const size_t first = pieces.size();
      if (!fan(z, poly, centre, centre_bary, int32_t(t), c, pieces)) continue;
      if (winds_around_origin(z)) {
        // Base vertex c lies inside the triangle: the fan turns about it, at
        // the point of the triangle that the fan just built puts it.
        Eigen::Vector3d at;
        const bool inside = locate_in_fan(pieces, first, Vec2::Zero(), at);
        pieces.resize(first);
        // Only a new vertex may lie inside an original triangle, and only one triangle may hold it.
        if (!inside || m.base_vertex_origin[c] >= 0 || held(c)) continue;
        at = at.cwiseMax(0.0) / at.cwiseMax(0.0).sum();
        if (!fan(z, poly, Vec2::Zero(), at, int32_t(t), c, pieces)) continue;
        out.holds = c;
        out.at = at;
      }
      out.laid = Laid::LaidOut;
      out.chart = c;
      return out;
    }
  return out;
}

}  // namespace

Overlay build_overlay(const ForwardMap& m, const BaseCharts& charts, const EdgeClassification& ec,
                      const Progress& progress, const char* stage, int threads) {
  Overlay out;
  const int64_t nf = m.original.num_faces;
  out.chart_of_triangle.assign(size_t(nf), Overlay::kNotLaidOut);
  out.base_vertex_point.assign(size_t(m.base.num_vertices), SurfacePoint());
  const Builder builder(m, charts, ec);
  out.reordered = builder.reordered();
  // The triangles in fixed chunks on every core (threads.h). A chunk knows
  // only its own triangles that hold a base vertex; where an earlier chunk's
  // triangle holds the same one, the later triangle is laid out again below,
  // knowing every earlier one, as one thread in triangle order would.
  const int chunks = nf < 4096 ? 1 : 16;
  struct Part {
    std::vector<OverlayPiece> pieces;
    std::vector<int64_t> first;  // per triangle of the chunk: its first piece
    std::vector<Layout> layout;
  };
  std::vector<Part> part(static_cast<size_t>(chunks));
  for_chunks(nf, chunks, threads, progress, stage,
             [&](int chunk, int64_t begin, int64_t end, const std::function<bool()>& go_on) {
               Part& p = part[size_t(chunk)];
               std::vector<int32_t> holding;  // base vertices this chunk's triangles hold
               std::vector<PolygonPoint> poly;
               std::vector<int32_t> faces, candidates;
               std::vector<Vec2> z;
               auto held = [&](int32_t c) { return std::find(holding.begin(), holding.end(), c) != holding.end(); };
               for (int64_t t = begin; t < end && go_on(); ++t) {
                 p.first.push_back(int64_t(p.pieces.size()));
                 p.layout.push_back(lay_out(m, charts, builder, t, held, poly, faces, z, candidates, p.pieces));
                 if (p.layout.back().holds >= 0) holding.push_back(p.layout.back().holds);
               }
               p.first.push_back(int64_t(p.pieces.size()));
             });
  std::vector<PolygonPoint> poly;
  std::vector<int32_t> faces, candidates;
  std::vector<Vec2> z;
  auto held = [&](int32_t c) { return out.base_vertex_point[size_t(c)].face >= 0; };
  for (int chunk = 0; chunk < chunks; ++chunk) {
    const Part& p = part[size_t(chunk)];
    const int64_t begin = nf * chunk / chunks;
    for (size_t i = 0; i < p.layout.size(); ++i) {
      progress.poll(stage);
      const int64_t t = begin + int64_t(i);
      Layout l = p.layout[i];
      if (l.holds >= 0 && held(l.holds))
        l = lay_out(m, charts, builder, t, held, poly, faces, z, candidates, out.pieces);
      else
        out.pieces.insert(out.pieces.end(), p.pieces.begin() + p.first[i], p.pieces.begin() + p.first[i + 1]);
      if (l.holds >= 0) out.base_vertex_point[size_t(l.holds)] = {int32_t(t), l.at};
      out.chart_of_triangle[size_t(t)] = l.chart;
      out.flat += l.laid == Laid::Flat;
      out.laid_out += l.laid == Laid::LaidOut;
      out.not_laid_out += l.laid == Laid::NotLaidOut;
    }
  }
  return out;
}

}  // namespace ecmaps
