// edge_classification: cross sequences and cross points (paper §2.4, §3 step 1).
// See edge_classification.h.
#include "ecmaps/edge_classification.h"

#include <array>
#include <algorithm>
#include <cmath>

#include "ecmaps/base_charts.h"
#include "ecmaps/flatten.h"
#include "ecmaps/threads.h"

namespace ecmaps {
namespace {

constexpr int kMaxTraceSteps = 256;
constexpr double kOnEdge = 1e-9;  // slack for a crossing to count as within a base edge

// The base's adjacency and its vertices' z^a charts: base_charts.h, the very
// charts the inverse map places its images in.
using Base = BaseCharts;

// Faces laid out in one plane: the first in its own frame, each next one
// unfolded across the edge it shares with the previous (the hinge map).
struct Unfolding {
  std::vector<int32_t> faces;
  std::vector<std::array<Vec2, 3>> z;

  void start(const Base& b, int32_t f) {
    const Face& t = b.face(f);
    const Vec3 &p0 = b.position(t[0]), &p1 = b.position(t[1]), &p2 = b.position(t[2]);
    const Vec3 e1 = p1 - p0, e2 = p2 - p0;
    const Vec3 x = e1.normalized(), y = e1.cross(e2).cross(e1).normalized();
    faces = {f};
    z = {{Vec2::Zero(), Vec2(e1.dot(x), 0.0), Vec2(e2.dot(x), e2.dot(y))}};
  }
  bool extend(const Base& b, int32_t g) {
    const int32_t f = faces.back();
    int32_t s[3];
    if (b.shared(f, g, s) != 2) return false;
    const Face &tf = b.face(f), &tg = b.face(g);
    const Vec2 pu = z.back()[corner_of(tf, s[0])], pv = z.back()[corner_of(tf, s[1])];
    const int far = 3 - corner_of(tg, s[0]) - corner_of(tg, s[1]);
    const double d = (pv - pu).norm();
    const double lu = (b.position(tg[far]) - b.position(s[0])).norm();
    const double lv = (b.position(tg[far]) - b.position(s[1])).norm();
    const double along = (lu * lu - lv * lv + d * d) / (2 * d);
    const double height = std::sqrt(std::max(lu * lu - along * along, 0.0));
    const Vec2 ex = (pv - pu) / d, ey(-ex.y(), ex.x());
    // The far vertex goes to the side of the edge opposite f's third vertex.
    const Vec2 third = z.back()[3 - corner_of(tf, s[0]) - corner_of(tf, s[1])];
    const double side = orient2d(pu, pv, third) > 0 ? -1.0 : 1.0;
    std::array<Vec2, 3> zg;
    zg[corner_of(tg, s[0])] = pu, zg[corner_of(tg, s[1])] = pv, zg[far] = pu + along * ex + side * height * ey;
    faces.push_back(g);
    z.push_back(zg);
    return true;
  }
  Vec2 point(const Base& b, size_t i, const double* w) const {
    (void)b;
    return w[0] * z[i][0] + w[1] * z[i][1] + w[2] * z[i][2];
  }
};

// Where segment p->q meets segment a->c: parameters along both, false if parallel.
bool intersect(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& c, double& t, double& s) {
  const Vec2 r = q - p, e = c - a;
  const double den = r.x() * e.y() - r.y() * e.x();
  if (!(std::abs(den) > 0)) return false;
  const Vec2 d = a - p;
  t = (d.x() * e.y() - d.y() * e.x()) / den;
  s = (d.x() * r.y() - d.y() * r.x()) / den;
  return true;
}

class Classifier {
 public:
  Classifier(const ForwardMap& m, const Base& b) : m_(m), b_(b) {}

  // The base face an original vertex is taken in: its own, unless it sits on a
  // base vertex (SurfacePoint::on_vertex), where the face around that vertex
  // closest to `toward` is used.
  int32_t face_of(int32_t i, int32_t toward_face) const {
    const SurfacePoint image = m_.image(i);
    const int32_t f = image.face;
    const int corner = image.on_vertex();
    if (corner < 0 || toward_face < 0) return f;
    const int32_t v = b_.face(f)[corner];
    int32_t best = f, best_case = 9;
    for (int32_t g : b_.mesh().vertex_faces(v)) {
      int c = relation(g, toward_face);
      if (c < best_case) best = g, best_case = c;
    }
    return best;
  }
  int relation(int32_t f, int32_t g) const {
    if (f == g) return 1;
    int32_t s[3];
    const int n = b_.shared(f, g, s);
    return n == 2 ? 2 : n == 1 ? 3 : 4;
  }

  // Original vertex i's barycentrics in face f: its own, or, where it sits on
  // a base vertex of f (face_of took another face around it), all the weight
  // on that corner.
  std::array<double, 3> bary_in(int32_t i, int32_t f) const {
    const SurfacePoint image = m_.image(i);
    if (f == image.face) return {image.bary[0], image.bary[1], image.bary[2]};
    const int c = image.on_vertex();
    const int32_t on = c >= 0 ? b_.face(image.face)[c] : -1;
    std::array<double, 3> w;
    for (int k = 0; k < 3; ++k) w[k] = b_.face(f)[k] == on ? 1.0 : 0.0;
    return w;
  }

  // Original vertex i's point in the chart of base vertex v, taken in face f
  // of v's ring (f is i's face, or one around the base vertex i sits on).
  Vec2 in_chart(int32_t i, int32_t f, int32_t v, const BaseChart& chart) const {
    return chart.point(b_.face(f), v, bary_in(i, f).data());
  }

  // The faces from fi to fj around their common vertex v, the way the
  // segment i -> j passes it. The paper takes the way with the smaller sum of
  // the faces' angles at v. Measured from the two points themselves, in v's
  // z^a chart, the side is exact: the segment passes v on the side it turns
  // (the ring runs counter-clockwise there), which is where the inverse map's
  // images lie, so the area test finds the same original face as exact
  // location. The angle sums decide only when the chart cannot.
  bool way_around(int32_t v, int32_t i, int32_t j, int32_t fi, int32_t fj, std::vector<int32_t>& seq) const {
    const BaseChart& chart = b_.chart(v);
    const Ring& ring = chart.ring;
    if (ring.faces.empty()) return false;  // v's faces are not one fan
    const int nf = int(ring.faces.size());
    const int a = int(std::find(ring.faces.begin(), ring.faces.end(), fi) - ring.faces.begin());
    const int e = int(std::find(ring.faces.begin(), ring.faces.end(), fj) - ring.faces.begin());
    if (a == nf || e == nf) return false;
    std::vector<int32_t> way[2];
    double sum[2] = {0, 0};
    for (int dir = 0; dir < 2; ++dir) {
      int k = a;
      for (int step = 0; step <= nf; ++step) {
        way[dir].push_back(ring.faces[k]);
        sum[dir] += b_.angle(ring.faces[k], v);
        if (k == e) break;
        const int next = dir == 0 ? k + 1 : k - 1;
        if (!ring.closed && (next < 0 || next >= nf)) {
          sum[dir] = INFINITY;  // an open ring cannot be walked past its ends
          break;
        }
        k = (next + nf) % nf;
      }
    }
    int pick = sum[0] <= sum[1] ? 0 : 1;
    if (chart.flattened && std::isfinite(sum[0]) && std::isfinite(sum[1])) {
      const double turn = orient2d(Vec2::Zero(), in_chart(i, fi, v, chart), in_chart(j, fj, v, chart));
      if (turn != 0) pick = turn > 0 ? 0 : 1;
    }
    if (!std::isfinite(sum[pick])) return false;
    seq = way[pick];
    return true;
  }

  // In v's chart, whether segment i -> j crosses the base edge from v to w in
  // its half nearer v.
  bool crosses_spoke(int32_t v, int32_t w, int32_t i, int32_t j, int32_t fi, int32_t fj) const {
    const BaseChart& chart = b_.chart(v);
    const int k = chart.ring.index_of(w);
    if (!chart.flattened || k < 0) return false;
    double t, s;
    return intersect(in_chart(i, fi, v, chart), in_chart(j, fj, v, chart), Vec2::Zero(), chart.z[k], t, s) &&
           t >= 0 && t <= 1 && s >= 0 && s <= 0.5;
  }

  // Cases 1-4 of §2.4; false when none fits.
  bool sequence(int32_t i, int32_t j, int32_t fi, int32_t fj, std::vector<int32_t>& seq, CrossCase& c) const {
    seq.clear();
    int32_t s[3];
    const int n = fi == fj ? 3 : b_.shared(fi, fj, s);
    if (fi == fj) {
      seq = {fi}, c = CrossCase::SameFace;
      return true;
    }
    if (n == 2) {
      seq = {fi, fj}, c = CrossCase::SharedEdge;
      // Where z^a widens the two faces' angles at a shared vertex past pi (a
      // cone flattened), the straight segment in that vertex's chart runs
      // round it the other way; the inverse map's images do, so this does too.
      // The two ends' charts can disagree: the end the crossing lies nearer to
      // decides (that is where a base vertex's location looks).
      std::vector<int32_t> way;
      for (int k = 0; k < 2; ++k)
        if (way_around(s[k], i, j, fi, fj, way) && way.size() > 2 &&
            !(crosses_spoke(s[1 - k], s[k], i, j, fi, fj))) {
          seq = way, c = CrossCase::SharedVertex;
          ++rerouted;
          break;
        }
      return true;
    }
    if (n == 1) {  // around the common vertex, the way with the smaller sum of angles
      if (!way_around(s[0], i, j, fi, fj, seq)) return false;
      c = CrossCase::SharedVertex;
      return true;
    }
    // No common vertex: F1 next to Fi, F2 next to Fj, F1 and F2 adjacent.
    const Face& ti = b_.face(fi);
    const Face& tj = b_.face(fj);
    for (int k = 0; k < 3; ++k) {
      const int32_t f1 = b_.across(fi, ti[k], ti[(k + 1) % 3]);
      if (f1 < 0) continue;
      for (int l = 0; l < 3; ++l) {
        const int32_t f2 = b_.across(fj, tj[l], tj[(l + 1) % 3]);
        if (f2 < 0 || f2 == f1) continue;
        if (b_.shared(f1, f2, s) == 2) {
          seq = {fi, f1, f2, fj}, c = CrossCase::FourFaces;
          return true;
        }
      }
    }
    return false;
  }

  // The straight line from i to j traced through faces unfolded one by one,
  // each time leaving the current face across the edge it crosses.
  bool trace(int32_t i, int32_t j, int32_t fi, int32_t fj, std::vector<int32_t>& seq) const {
    Unfolding u;
    u.start(b_, fi);
    const Vec2 p = u.point(b_, 0, bary_in(i, fi).data());
    // Aim at j's point in space, projected into each new face's plane.
    for (int step = 0; step < kMaxTraceSteps; ++step) {
      const int32_t g = u.faces.back();
      if (g == fj) {
        seq = u.faces;
        return true;
      }
      const Face& t = b_.face(g);
      // Direction: towards j's point in space, through g's plane.
      const Vec3 o = b_.position(t[0]);
      const Vec3 e1 = b_.position(t[1]) - o, e2 = b_.position(t[2]) - o;
      const Vec3 x = e1.normalized(), y = e1.cross(e2).cross(e1).normalized();
      const Vec3 target = m_.image(j).position(b_.view());
      // g's frame in the unfolding: map its local frame onto the unfolded corners.
      const std::array<Vec2, 3>& zg = u.z.back();
      const Vec2 local(target.dot(x) - o.dot(x), target.dot(y) - o.dot(y));
      const Vec2 l1((e1).dot(x), 0.0), l2(e2.dot(x), e2.dot(y));
      Eigen::Matrix2d L, Z;
      L << l1, l2;
      Z << zg[1] - zg[0], zg[2] - zg[0];
      const Vec2 q = zg[0] + Z * L.inverse() * local;
      int exit_edge = -1;
      double best_t = INFINITY;
      for (int k = 0; k < 3; ++k) {
        double tt, ss;
        if (!intersect(p, q, zg[k], zg[(k + 1) % 3], tt, ss)) continue;
        if (ss < -kOnEdge || ss > 1 + kOnEdge || tt <= 1e-12) continue;
        const int32_t h = b_.across(g, t[k], t[(k + 1) % 3]);
        if (h < 0 || std::find(u.faces.begin(), u.faces.end(), h) != u.faces.end()) continue;
        if (tt < best_t) best_t = tt, exit_edge = k;
      }
      if (exit_edge < 0) return false;
      if (!u.extend(b_, b_.across(g, t[exit_edge], t[(exit_edge + 1) % 3]))) return false;
    }
    return false;
  }

  // Cross points of an edge whose faces all hold base vertex v (case 3, or
  // case 2 across a base edge from v), in v's z^a chart: there the segment is straight and passes v on the side the
  // sequence was chosen by, while in an unfolding of the faces no straight
  // segment exists once their angles at v sum past pi. False when v has no
  // chart or the segment misses a base edge of the sequence there (when
  // `exact`), leaving out.cross_points as it was.
  bool in_vertex_chart(int32_t v, bool exact, int32_t edge, int32_t i, int32_t j, const std::vector<int32_t>& seq,
                       EdgeClassification& out, double diag, double edge_length) const {
    const BaseChart& chart = b_.chart(v);
    if (!chart.flattened) return false;
    for (int32_t f : seq)
      if (corner_of(b_.face(f), v) < 0) return false;
    const Vec2 p = in_chart(i, seq.front(), v, chart), q = in_chart(j, seq.back(), v, chart);
    const size_t n = seq.size(), first = out.cross_points.size();
    auto fail = [&] {
      out.cross_points.resize(first);
      return false;
    };
    for (size_t k = 0; k + 1 < n; ++k) {
      int32_t sh[3];
      if (b_.shared(seq[k], seq[k + 1], sh) != 2) return fail();
      const int32_t w = sh[0] == v ? sh[1] : sh[0];
      const int r = chart.ring.index_of(w);
      double t_exact = double(k + 1) / double(n), along = 0.5;  // along the spoke from v
      if (r < 0 || !intersect(p, q, Vec2::Zero(), chart.z[size_t(r)], t_exact, along)) return fail();
      if (exact && !(t_exact >= 0 && t_exact <= 1 && along >= 0 && along <= 1)) return fail();
      t_exact = std::clamp(t_exact, 0.0, 1.0);
      along = std::clamp(along, 0.0, 1.0);
      const double t = n > 2 ? double(k + 1) / double(n) : t_exact;  // the paper's equal division for n > 2
      if (n > 2) {
        const double dev = std::abs(t - t_exact) * edge_length / diag;
        out.division_deviation_mean += dev;
        out.division_deviation_max = std::max(out.division_deviation_max, dev);
        ++out.divided_points;
      }
      const int32_t bu = std::min(v, w), bv = std::max(v, w);
      out.cross_points.push_back({edge, t, t_exact, bu, bv, bu == v ? along : 1.0 - along});
    }
    return true;
  }

  // Cross points in the chart of a base vertex that all of seq's faces hold
  // (see in_vertex_chart). Across one base edge (case 2), the chart of the
  // end that one of the edge's two triangles can only lie in, else of the
  // smaller id: the chart the overlay lays such a triangle out in (overlay.h),
  // so that its polygon there is the straight chart triangle. False: the
  // hinge or the unfolding answers.
  bool around_vertex(int32_t edge, int32_t i, int32_t j, const std::array<int32_t, 2>& apex,
                     const std::vector<int32_t>& seq, EdgeClassification& out, double diag, double edge_length) const {
    std::vector<int32_t> order(b_.face(seq[0]).begin(), b_.face(seq[0]).end());
    if (seq.size() == 2) {
      int32_t sh[3];
      if (b_.shared(seq[0], seq[1], sh) != 2) return false;
      order = {std::min(sh[0], sh[1]), std::max(sh[0], sh[1])};
      // The chart a triangle of the edge can only lie in (the one end all
      // its corners' faces hold), so that its polygon there is straight.
      for (int32_t k : apex) {
        if (k < 0) continue;
        const bool first = holds_triangle(order[0], i, j, k), second = holds_triangle(order[1], i, j, k);
        if (second && !first) std::swap(order[0], order[1]);
        if (first != second) break;
      }
    }
    for (bool exact : {true, false})
      for (int32_t v : order)
        if (in_vertex_chart(v, exact || seq.size() == 2, edge, i, j, seq, out, diag, edge_length)) return true;
    return false;
  }

  // Cross points along a sequence (§3 step 1): exact crossings of the unfolded
  // segment, and the paper's positions on E (hinge for n = 2, equal division).
  // Whether base vertex c is a corner of the faces of all three corners i, j, k.
  bool holds_triangle(int32_t c, int32_t i, int32_t j, int32_t k) const {
    for (int32_t v : {i, j, k})
      if (m_.vertex_face[v] < 0 || corner_of(b_.face(m_.vertex_face[v]), c) < 0) return false;
    return true;
  }

  void cross_points(int32_t edge, int32_t i, int32_t j, const std::array<int32_t, 2>& apex,
                    const std::vector<int32_t>& seq, EdgeClassification& out,
                    double diag, double edge_length) const {
    if (seq.size() < 2) return;
    if (around_vertex(edge, i, j, apex, seq, out, diag, edge_length)) return;
    Unfolding u;
    u.start(b_, seq[0]);
    for (size_t k = 1; k < seq.size(); ++k)
      if (!u.extend(b_, seq[k])) return;
    const Vec2 p = u.point(b_, 0, bary_in(i, seq.front()).data());
    const Vec2 q = u.point(b_, seq.size() - 1, bary_in(j, seq.back()).data());
    const size_t n = seq.size();
    for (size_t k = 0; k + 1 < n; ++k) {
      int32_t s[3];
      b_.shared(seq[k], seq[k + 1], s);
      const int32_t bu = std::min(s[0], s[1]), bv = std::max(s[0], s[1]);
      const Vec2 a = u.z[k][corner_of(b_.face(seq[k]), bu)], c = u.z[k][corner_of(b_.face(seq[k]), bv)];
      double t_exact = double(k + 1) / double(n), s_exact = 0.5;
      intersect(p, q, a, c, t_exact, s_exact);
      t_exact = std::clamp(t_exact, 0.0, 1.0);
      s_exact = std::clamp(s_exact, 0.0, 1.0);
      double t = t_exact;
      if (n > 2) {
        t = double(k + 1) / double(n);
        const double dev = std::abs(t - t_exact) * edge_length / diag;
        out.division_deviation_mean += dev;
        out.division_deviation_max = std::max(out.division_deviation_max, dev);
        ++out.divided_points;
      }
      out.cross_points.push_back({edge, t, t_exact, bu, bv, s_exact});
    }
  }

 private:
  const ForwardMap& m_;
  const Base& b_;

 public:
  mutable int64_t rerouted = 0;  // case-2 edges sent round a vertex by its chart
};

}  // namespace

EdgeClassification classify_edges(const ForwardMap& m) {
  return classify_edges(m, BaseCharts(m.base));
}

EdgeClassification classify_edges(const ForwardMap& m, const BaseCharts& base, const Progress& progress,
                                  const char* stage, int threads) {
  EdgeClassification out;
  for (int64_t f = 0; f < m.original.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      int32_t a = m.original.faces[3 * f + k], b = m.original.faces[3 * f + (k + 1) % 3];
      out.edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(out.edges.begin(), out.edges.end());
  out.edges.erase(std::unique(out.edges.begin(), out.edges.end()), out.edges.end());
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (int64_t v = 0; v < m.original.num_vertices; ++v)
    if (m.vertex_face[v] >= 0) lo = lo.cwiseMin(m.original.vertex(v)), hi = hi.cwiseMax(m.original.vertex(v));
  const double diag = std::max((hi - lo).norm(), 1e-300);

  // Each edge's triangles, by their third corners (-1: none).
  std::vector<std::array<int32_t, 2>> apex(out.edges.size(), {-1, -1});
  for (int64_t f = 0; f < m.original.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = m.original.faces[3 * f + k], b = m.original.faces[3 * f + (k + 1) % 3];
      const std::array<int32_t, 2> key{std::min(a, b), std::max(a, b)};
      auto& two = apex[size_t(std::lower_bound(out.edges.begin(), out.edges.end(), key) - out.edges.begin())];
      (two[0] < 0 ? two[0] : two[1]) = m.original.faces[3 * f + (k + 2) % 3];
    }
  // The edges in fixed chunks on every core (threads.h), each chunk's
  // sequences and cross points joined in order: the result does not depend on
  // the thread count.
  const int64_t ne = int64_t(out.edges.size());
  const int chunks = ne < 4096 ? 1 : 16;
  std::vector<EdgeClassification> part(static_cast<size_t>(chunks));
  std::vector<int64_t> rerouted(static_cast<size_t>(chunks), 0);
  for_chunks(ne, chunks, threads, progress, stage,
             [&](int chunk, int64_t begin, int64_t end, const std::function<bool()>& go_on) {
               EdgeClassification& p = part[size_t(chunk)];
               Classifier classifier(m, base);
               std::vector<int32_t> seq;
               p.sequence_start.push_back(0);
               for (int64_t e = begin; e < end && go_on(); ++e) {
                 const int32_t i = out.edges[e][0], j = out.edges[e][1];
                 const int32_t fi = classifier.face_of(i, m.vertex_face[j]);
                 const int32_t fj = classifier.face_of(j, fi);
                 CrossCase c = CrossCase::Failed;
                 if (!classifier.sequence(i, j, fi, fj, seq, c))
                   c = classifier.trace(i, j, fi, fj, seq) ? CrossCase::Traced : CrossCase::Failed;
                 if (c == CrossCase::Failed) seq.clear();
                 p.cases.push_back(c);
                 ++p.case_count[int(c)];
                 p.sequence_faces.insert(p.sequence_faces.end(), seq.begin(), seq.end());
                 p.sequence_start.push_back(int64_t(p.sequence_faces.size()));
                 classifier.cross_points(int32_t(e), i, j, apex[size_t(e)], seq, p, diag,
                                         (m.original.vertex(i) - m.original.vertex(j)).norm());
               }
               rerouted[size_t(chunk)] = classifier.rerouted;
             });
  out.sequence_start.push_back(0);
  for (int chunk = 0; chunk < chunks; ++chunk) {
    const EdgeClassification& p = part[size_t(chunk)];
    out.cases.insert(out.cases.end(), p.cases.begin(), p.cases.end());
    const int64_t offset = int64_t(out.sequence_faces.size());
    for (size_t k = 1; k < p.sequence_start.size(); ++k) out.sequence_start.push_back(offset + p.sequence_start[k]);
    out.sequence_faces.insert(out.sequence_faces.end(), p.sequence_faces.begin(), p.sequence_faces.end());
    out.cross_points.insert(out.cross_points.end(), p.cross_points.begin(), p.cross_points.end());
    for (int c = 0; c < 7; ++c) out.case_count[c] += p.case_count[c];
    out.division_deviation_mean += p.division_deviation_mean;
    out.division_deviation_max = std::max(out.division_deviation_max, p.division_deviation_max);
    out.divided_points += p.divided_points;
    out.rerouted += rerouted[size_t(chunk)];
  }
  if (out.divided_points) out.division_deviation_mean /= double(out.divided_points);
  return out;
}

std::vector<BaseEdgeCurve> base_edge_curves(const ForwardMap& m, const EdgeClassification& ec,
                                            const std::vector<SurfacePoint>& base_points) {
  auto surface = [&](const SurfacePoint& s) { return s.position(m.original); };
  std::vector<BaseEdgeCurve> curves;
  std::vector<std::pair<std::pair<int32_t, int32_t>, size_t>> keyed;  // base edge -> cross point
  for (size_t c = 0; c < ec.cross_points.size(); ++c)
    keyed.push_back({{ec.cross_points[c].base_u, ec.cross_points[c].base_v}, c});
  std::sort(keyed.begin(), keyed.end(), [&](const auto& x, const auto& y) {
    if (x.first != y.first) return x.first < y.first;
    return ec.cross_points[x.second].s < ec.cross_points[y.second].s;
  });
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (int64_t f = 0; f < m.base.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      int32_t a = m.base.faces[3 * f + k], b = m.base.faces[3 * f + (k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  size_t cursor = 0;
  for (const auto& [u, v] : edges) {
    BaseEdgeCurve curve{u, v, {surface(base_points[u])}, {-1}, {0.0}};
    while (cursor < keyed.size() && keyed[cursor].first < std::make_pair(u, v)) ++cursor;
    for (; cursor < keyed.size() && keyed[cursor].first == std::make_pair(u, v); ++cursor) {
      const CrossPoint& c = ec.cross_points[keyed[cursor].second];
      const Vec3 a = m.original.vertex(ec.edges[c.edge][0]), b = m.original.vertex(ec.edges[c.edge][1]);
      curve.points.push_back(a + c.t * (b - a));
      curve.via_edge.push_back(c.edge);
      curve.via_t.push_back(c.t);
    }
    curve.points.push_back(surface(base_points[v]));
    curve.via_edge.push_back(-1);
    curve.via_t.push_back(0.0);
    curves.push_back(std::move(curve));
  }
  return curves;
}

}  // namespace ecmaps
