// inverse_map: parameter points back onto the original surface (paper §3).
// See inverse_map.h.
#include "ecmaps/inverse_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <unordered_set>

#include "ecmaps/base_charts.h"
#include "ecmaps/edge_classification.h"
#include "ecmaps/flatten.h"
#include "ecmaps/geometry.h"
#include "ecmaps/overlay.h"

namespace ecmaps {
namespace {

constexpr double kInside = -1e-9;  // barycentric slack for "inside an image"
// Chord triangles across a fold of the base leave thin gaps in space; a point
// in one takes the nearest image of its cell when that is this close.
constexpr double kNearMiss = -0.05;
constexpr double kInPlane = 1e-9;  // relative distance of an image lying in its base face
// Space decides among the images near the point in the chart; one this far
// outside in barycentrics lies across (a feature chain, the chart's straight
// line) and may not win just because its plane holds the point's foot.
constexpr double kChartReach = -0.05;
// A corner's chart joins the blend of a held triangle's barycentrics (locate)
// with a weight that fades out as the point lies this far outside the
// triangle's image there: a wide fade keeps the blend's gradient small.
constexpr double kBlendReach = -0.2;
// Two overlay pieces holding a point agree when they put it this close on the
// original surface (in its bounding-box diagonals): one point, on their
// common side, up to round-off.
constexpr double kSamePoint = 1e-9;

// An original triangle's image in a chart, kept as the affine map that takes a
// chart point to its barycentrics (b1, b2) = inverse * (p - origin).
struct Image {
  int32_t triangle;
  bool outer;  // a corner lies in a face outside the ring (VertexChart): only nearly conformal there
  bool canonical = false;  // this chart is the triangle's own (see build())
  Vec2 origin;
  Eigen::Matrix2d inverse;
  Eigen::Vector3d barycentric(const Vec2& p) const {
    const Vec2 b = inverse * (p - origin);
    return Eigen::Vector3d(1.0 - b.x() - b.y(), b.x(), b.y());
  }
  // Its box, from its corners (kept out of the struct: lookups touch less memory).
  void box(Vec2& lo, Vec2& hi) const {
    const Eigen::Matrix2d edges = inverse.inverse();
    const Vec2 b = origin + edges.col(0), c = origin + edges.col(1);
    lo = origin.cwiseMin(b).cwiseMin(c), hi = origin.cwiseMax(b).cwiseMax(c);
  }
};
Image make_image(int32_t triangle, const Vec2 z[3], bool outer = false) {
  Eigen::Matrix2d edges;
  edges << z[1] - z[0], z[2] - z[0];
  return {triangle, outer, false, z[0], edges.inverse()};
}

// A uniform grid x grid index of images by their boxes, as CSR: the images
// of cell c are items[start[c]] .. items[start[c + 1] - 1].
// The images are first put in the order of their boxes' first cells, so that
// the images of one cell lie together in memory (lookups are memory-bound).
template <typename T, typename CellOf>
void bucket_images(std::vector<T>& images, int grid, CellOf cell, std::vector<int32_t>& start,
                   std::vector<int32_t>& items) {
  {
    std::vector<std::pair<int64_t, int32_t>> order(images.size());
    for (size_t i = 0; i < images.size(); ++i) {
      Vec2 lo, hi;
      images[i].box(lo, hi);
      const auto a = cell(lo);
      order[i] = {int64_t(a[1]) * grid + a[0], int32_t(i)};
    }
    std::sort(order.begin(), order.end());
    std::vector<T> sorted;
    sorted.reserve(images.size());
    for (const auto& o : order) sorted.push_back(images[o.second]);
    images.swap(sorted);
  }
  std::vector<int32_t> count(size_t(grid) * grid + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < images.size(); ++i) {
      Vec2 lo, hi;
      images[i].box(lo, hi);
      const auto a = cell(lo), b = cell(hi);
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x) {
          if (pass == 0)
            ++count[size_t(y) * grid + x + 1];
          else
            items[count[size_t(y) * grid + x]++] = int32_t(i);
        }
    }
    if (pass == 0) {
      for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
      start = count;
      items.resize(count.back());
    } else {
      count = start;
    }
  }
}

// A uniform grid x grid over the boxes of `items` (between lo and lo + grid
// x step): the cell of a point, and the index built (bucket_images). The
// charts' images and the overlay's pieces are found through one each.
inline std::array<int, 2> grid_cell(const Vec2& p, const Vec2& lo, const Vec2& step, int grid) {
  return {std::clamp(int(std::floor((p.x() - lo.x()) / step.x())), 0, grid - 1),
          std::clamp(int(std::floor((p.y() - lo.y()) / step.y())), 0, grid - 1)};
}
template <typename T>
void index_boxes(std::vector<T>& items, int& grid, Vec2& lo, Vec2& step, std::vector<int32_t>& cell_start,
                 std::vector<int32_t>& cell_items) {
  grid = std::clamp(int(3 * std::sqrt(double(items.size()))), 1, 1024);  // measured best: BM_ToSurface
  Vec2 hi = Vec2::Constant(-INFINITY);
  lo = Vec2::Constant(INFINITY);
  for (const T& im : items) {
    Vec2 a, b;
    im.box(a, b);
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  if (items.empty()) lo = hi = Vec2::Zero();
  step = ((hi - lo) / double(grid)).cwiseMax(Vec2::Constant(1e-300));
  const Vec2 l = lo, st = step;
  const int g = grid;
  bucket_images(
      items, grid, [&](const Vec2& q) { return grid_cell(q, l, st, g); }, cell_start, cell_items);
}

// The z^a map of a base vertex's 1-ring (closed exactly: no seam; shared with
// the edge classification, base_charts.h), the faces just outside the ring
// unfolded across its outer edges, the images of the original triangles whose
// corners all lie in those faces, and a uniform grid over the images' box.
struct VertexChart {
  const BaseChart* base_chart = nullptr;
  const Ring& ring() const { return base_chart->ring; }
  const std::vector<Vec2>& z() const { return base_chart->z; }
  std::vector<Image> images;
  int grid = 1;
  Vec2 lo = Vec2::Zero(), step = Vec2::Ones();
  std::vector<int32_t> cell_start, cell_items;

  // Chart position of a point of one of the ring's faces or of the faces just
  // outside it (BaseChart::position), or false.
  bool position(int32_t f, const double* w, Vec2& out, bool* outer = nullptr) const {
    return base_chart->position(f, w, out, outer);
  }
  std::array<int, 2> cell(const Vec2& p) const { return grid_cell(p, lo, step, grid); }
  void index() { index_boxes(images, grid, lo, step, cell_start, cell_items); }
};

// The images lying inside one base face, in that face's barycentric
// coordinates (w1, w2), where a point's test is exact and cheap.
struct FlatImages {
  std::vector<Image> images;
  int grid = 1;
  std::vector<int32_t> cell_start, cell_items;
  std::array<int, 2> cell(const Vec2& q) const {
    return {std::clamp(int(q.x() * grid), 0, grid - 1), std::clamp(int(q.y() * grid), 0, grid - 1)};
  }
  void index() {
    grid = std::max(1, int(std::sqrt(double(images.size()))));
    bucket_images(
        images, grid, [&](const Vec2& q) { return cell(q); }, cell_start, cell_items);
  }
};

// An overlay piece (overlay.h) in its chart: the affine map to its own
// barycentrics, and its corners on the original triangle.
struct PieceImage : Image {
  std::array<Eigen::Vector3d, 3> corners;
  Eigen::Vector3d on_triangle(const Eigen::Vector3d& l) const { return l[0] * corners[0] + l[1] * corners[1] + l[2] * corners[2]; }
};

// The overlay pieces that hold a point (on their shared sides, several).
struct Holders {
  static constexpr int kMax = 8;
  SurfacePoint best;
  double score = -INFINITY;
  SurfacePoint all[kMax];
  int n = 0;
  void add(const SurfacePoint& s, double min_bary) {
    if (n < kMax) all[n++] = s;
    if (min_bary > score) score = min_bary, best = s;
  }
};

// The overlay pieces laid out in one base vertex's chart, in a uniform grid.
struct PieceGrid {
  std::vector<PieceImage> pieces;
  int grid = 1;
  Vec2 lo = Vec2::Zero(), step = Vec2::Ones();
  std::vector<int32_t> cell_start, cell_items;
  std::array<int, 2> cell(const Vec2& p) const { return grid_cell(p, lo, step, grid); }
  void index() { index_boxes(pieces, grid, lo, step, cell_start, cell_items); }
  // The pieces holding chart point p: the best (the largest smallest
  // barycentric) with p's point on its original triangle, and the others'.
  void holding(const Vec2& p, Holders& held) const {
    if (pieces.empty()) return;
    const auto c = cell(p);
    const size_t i = size_t(c[1]) * grid + c[0];
    for (int32_t k = cell_start[i]; k < cell_start[i + 1]; ++k) {
      const PieceImage& im = pieces[cell_items[k]];
      const Eigen::Vector3d l = im.barycentric(p);
      if (l.minCoeff() >= kInside) held.add({im.triangle, im.on_triangle(l)}, l.minCoeff());
    }
  }
};

}  // namespace

struct InverseMap::Impl {
  ForwardMap map;
  int threads;              // the cores it was built on (0: every core), for its users too
  BaseCharts base_charts;   // the base's adjacency and z^a charts (base_charts.h)
  const CollapseMesh& base;  // base_charts' mesh
  std::vector<SurfacePoint> base_points;  // each base vertex on the original surface
  std::vector<BaseVertexLocation> base_location;  // ... and how it was found
  // One per base vertex, on base_charts' chart. A chart's images are built
  // on first use (chart_images()): the overlay answers nearly every point,
  // so most charts are never searched, and building them all cost more than
  // the overlay (828k-face fandisk: 3.0 of 6.0 s).
  mutable std::vector<VertexChart> charts;
  std::unique_ptr<std::once_flag[]> chart_built;
  // Original vertex -> its triangles, base face -> the original vertices in
  // it (CSR), which a chart's images are gathered from.
  std::vector<int32_t> faces_of_start, faces_of, points_in_start, points_in;
  EdgeClassification classification;  // the cross points the overlay cuts along
  Overlay overlay;                    // the map as pieces (overlay.h): the exact answer
  std::vector<PieceGrid> pieces;      // the overlay's pieces, per base vertex's chart
  // Per base face: the charts it lies just outside the ring of, with its
  // corners' positions there (pieces of triangles reaching past a ring).
  std::vector<std::vector<std::pair<int32_t, std::array<Vec2, 3>>>> outer_charts;
  mutable std::atomic<int64_t> outside_pieces{0};
  double original_diagonal = 0;  // of the original mesh's bounding box
  std::vector<Vec3> base_point;     // each original vertex's point on the base, in space
  std::vector<FlatImages> flat;     // per base face
  // For base face f and its corner k: f's three corners in corner k's chart.
  std::vector<std::array<std::array<Vec2, 3>, 3>> face_in_chart;
  mutable std::atomic<int64_t> fallbacks{0};

  // The stage begins before the charts are built (they tick under it).
  static const MeshView& started(const ForwardMap& m, const Progress& progress) {
    progress.report("inverse map", 0.0);
    return m.base;
  }
  Impl(const ForwardMap& m, const Progress& progress, int threads_)
      : map(m), threads(threads_), base_charts(started(m, progress), progress, "inverse map"), base(base_charts.mesh()) {
    build(progress);
    build_overlay_grids(progress, threads);
    locate_base_vertices(progress);
    progress.report("inverse map", 1.0);
  }

  // Each base vertex on the original surface (inverse_map.h): an original
  // vertex is itself; a new vertex is located at the origin of its own chart,
  // among the images built there, else at the nearest image anywhere. The
  // back-map (backmap.h) reads the result; locate() answers with it on a
  // base vertex.
  void locate_base_vertices(const Progress& progress) {
    const int64_t nb = map.base.num_vertices;
    std::vector<int32_t> first_face(map.original.num_vertices, -1);
    for (int64_t t = map.original.num_faces - 1; t >= 0; --t)
      for (int k = 0; k < 3; ++k) first_face[map.original.faces[3 * t + k]] = int32_t(t);
    base_points.assign(nb, SurfacePoint());
    base_location.assign(nb, BaseVertexLocation::Original);
    for (int32_t j = 0; j < nb; ++j) {
      progress.tick("inverse map");
      SurfacePoint& out = base_points[j];
      const int32_t o = map.base_vertex_origin[j];
      if (o >= 0) {
        out.face = first_face[o];
        for (int k = 0; k < 3; ++k) out.bary[k] = map.original.faces[3 * out.face + k] == o ? 1.0 : 0.0;
        continue;
      }
      // The overlay's point, where an original triangle winds around it: the
      // one the pieces around it answer with.
      if (overlay.base_vertex_point[j].face >= 0) {
        out = overlay.base_vertex_point[j];
        base_location[j] = BaseVertexLocation::InChart;
        continue;
      }
      // The ring's own images first: one reaching outside the ring is only
      // nearly conformal there and may cover the centre wrongly.
      double best = -INFINITY;
      for (bool outer : {false, true}) {
        if (best >= kInside) break;
        for (const Image& im : chart_images(j).images) {
          if (im.outer != outer) continue;
          const Eigen::Vector3d b = im.barycentric(Vec2::Zero());
          if (b.minCoeff() > best) best = b.minCoeff(), out = {im.triangle, b};
        }
      }
      if (out.face < 0) {
        out = nearest_image(map, base_point, base.position(j));
        base_location[j] = BaseVertexLocation::Anywhere;
        continue;
      }
      base_location[j] = best >= kInside ? BaseVertexLocation::InChart : BaseVertexLocation::NearestInChart;
      out.bary = out.bary.cwiseMax(0.0);
      out.bary /= out.bary.sum();
    }
  }

  void build_overlay_grids(const Progress& progress, int threads) {
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (int64_t v = 0; v < map.original.num_vertices; ++v)
      if (map.vertex_face[v] >= 0) lo = lo.cwiseMin(map.original.vertex(v)), hi = hi.cwiseMax(map.original.vertex(v));
    original_diagonal = std::max((hi - lo).norm(), 1e-300);
    classification = classify_edges(map, base_charts, progress, "inverse map", threads);
    overlay = build_overlay(map, base_charts, classification, progress, "inverse map", threads);
    pieces.resize(size_t(map.base.num_vertices));
    for (const OverlayPiece& piece : overlay.pieces) {
      const Vec2 z[3] = {piece.z[0], piece.z[1], piece.z[2]};
      PieceImage im;
      static_cast<Image&>(im) = make_image(piece.triangle, z);
      im.corners = piece.bary;
      pieces[size_t(piece.chart)].pieces.push_back(im);
    }
    for (PieceGrid& g : pieces) {
      progress.tick("inverse map");
      g.index();
    }
    outer_charts.resize(size_t(map.base.num_faces));
    for (int32_t u = 0; u < map.base.num_vertices; ++u) {
      const BaseChart& c = base_charts.chart(u);
      if (pieces[size_t(u)].pieces.empty()) continue;
      for (size_t i = 0; i < c.outer_faces.size(); ++i)
        if (c.outer_unfolded[i]) outer_charts[size_t(c.outer_faces[i])].push_back({u, c.outer_z[i]});
    }
  }

  void build(const Progress& progress) {
    const int64_t nb = map.base.num_vertices;
    base_point = base_points_of_vertices(map);
    auto csr = [](int64_t n, std::vector<int32_t>& start, std::vector<int32_t>& items, auto each) {
      start.assign(size_t(n) + 1, 0);
      each([&](int64_t key, int32_t) { ++start[size_t(key) + 1]; });
      for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
      items.resize(size_t(start.back()));
      std::vector<int32_t> fill(start.begin(), start.end() - 1);
      each([&](int64_t key, int32_t item) { items[size_t(fill[size_t(key)]++)] = item; });
    };
    csr(map.original.num_vertices, faces_of_start, faces_of, [&](auto add) {
      for (int64_t t = 0; t < map.original.num_faces; ++t)
        for (int k = 0; k < 3; ++k) add(map.original.faces[3 * t + k], int32_t(t));
    });
    csr(map.base.num_faces, points_in_start, points_in, [&](auto add) {
      for (int64_t i = 0; i < map.original.num_vertices; ++i)
        if (map.vertex_face[i] >= 0) add(map.vertex_face[i], int32_t(i));
    });
    charts.resize(nb);
    chart_built = std::make_unique<std::once_flag[]>(size_t(nb));
    for (int32_t u = 0; u < nb; ++u) charts[u].base_chart = &base_charts.chart(u);
    // Triangles whose three corners lie in one base face: that face's flat images.
    flat.resize(map.base.num_faces);
    for (int64_t t = 0; t < map.original.num_faces; ++t) {
      progress.poll("inverse map");
      const int32_t* tv = map.original.faces + 3 * t;
      const int32_t g = map.vertex_face[tv[0]];
      if (g < 0 || map.vertex_face[tv[1]] != g || map.vertex_face[tv[2]] != g) continue;
      Vec2 q[3];
      for (int k = 0; k < 3; ++k) q[k] = Vec2(map.vertex_bary[3 * tv[k] + 1], map.vertex_bary[3 * tv[k] + 2]);
      if (!(orient2d(q[0], q[1], q[2]) > 0)) continue;
      flat[g].images.push_back(make_image(int32_t(t), q));
    }
    for (auto& fi : flat) {
      fi.index();
      progress.tick("inverse map");
    }
    face_in_chart.resize(map.base.num_faces);
    for (int32_t f = 0; f < map.base.num_faces; ++f)
      for (int k = 0; k < 3; ++k) {
        const int32_t u = map.base.faces[3 * f + k];
        for (int c = 0; c < 3; ++c) {
          double w[3] = {0, 0, 0};
          w[c] = 1.0;
          if (!charts[u].position(f, w, face_in_chart[f][k][c])) face_in_chart[f][k][c] = Vec2::Zero();
        }
      }
  }

  // Chart u with its images, built on first use (thread-safe: locate() is).
  const VertexChart& chart_images(int32_t u) const {
    std::call_once(chart_built[size_t(u)], [&] { fill_chart(u); });
    return charts[size_t(u)];
  }

  // The images of chart u: every original triangle with a corner in u's ring,
  // in the order of the ring's faces, their points and those points'
  // triangles, each once.
  void fill_chart(int32_t u) const {
    VertexChart& chart = charts[size_t(u)];
    if (!chart.base_chart->flattened) return;  // no fan, or a degenerate ring: no images
    std::unordered_set<int32_t> seen;
    for (int32_t g : chart.ring().faces)
      for (int32_t i = points_in_start[size_t(g)]; i < points_in_start[size_t(g) + 1]; ++i) {
        const int32_t q = points_in[size_t(i)];
        for (int32_t j = faces_of_start[size_t(q)]; j < faces_of_start[size_t(q) + 1]; ++j) {
          const int32_t t = faces_of[size_t(j)];
          if (!seen.insert(t).second) continue;
          Vec2 z[3];
          bool outer = false;
          if (!place(chart, t, z, outer)) continue;
          Image im = make_image(t, z, outer);
          im.canonical = !outer && own_chart(t) == u;
          chart.images.push_back(im);
        }
      }
    chart.index();
  }

  // Triangle t's corners in chart u, if the chart places them all and the
  // image is not turned over there: one turned over by the chart's angle
  // scaling (it faces the right way in space) would cover other points.
  bool place(const VertexChart& chart, int32_t t, Vec2 z[3], bool& outer) const {
    outer = false;
    for (int k = 0; k < 3; ++k) {
      const int32_t v = map.original.faces[3 * t + k];
      if (!chart.position(map.vertex_face[v], map.vertex_bary + 3 * v, z[k], &outer)) return false;
    }
    return orient2d(z[0], z[1], z[2]) > 0;
  }

  // Each original triangle's own chart: of the charts that place it within
  // their ring (those of the base vertices its corners' faces share), the one
  // whose centre is nearest to it on the base (ties: the smaller id). Where
  // the chart's own images answer, every point gets the same answer from
  // whichever corner's chart asks, so the map does not jump between charts.
  int32_t own_chart(int32_t t) const {
    const int32_t* tv = map.original.faces + 3 * t;
    int32_t g[3];
    for (int k = 0; k < 3; ++k)
      if ((g[k] = map.vertex_face[tv[k]]) < 0) return -1;
    const Vec3 c = (base_point[tv[0]] + base_point[tv[1]] + base_point[tv[2]]) / 3.0;
    int32_t owner = -1;
    double nearest = INFINITY;
    for (int i = 0; i < 3; ++i) {
      const int32_t u = map.base.faces[3 * g[0] + i];
      bool shared = true;
      for (int k = 1; k < 3 && shared; ++k)
        shared = map.base.faces[3 * g[k]] == u || map.base.faces[3 * g[k] + 1] == u || map.base.faces[3 * g[k] + 2] == u;
      if (!shared || !charts[size_t(u)].base_chart->flattened) continue;
      Vec2 z[3];
      bool outer = false;
      if (!place(charts[size_t(u)], t, z, outer) || outer) continue;
      const double d = (c - base.position(u)).squaredNorm();
      if (d < nearest || (d == nearest && u < owner)) nearest = d, owner = u;
    }
    return owner;
  }

  // The chart of the face's corner with the largest weight (ties: the smaller
  // vertex id), so that a point on a shared edge uses one chart from both sides.
  int chart_corner(int32_t f, const Eigen::Vector3d& w) const {
    int best = 0;
    for (int k = 1; k < 3; ++k) {
      const int32_t vk = map.base.faces[3 * f + k], vb = map.base.faces[3 * f + best];
      if (w[k] > w[best] || (w[k] == w[best] && vk < vb)) best = k;
    }
    return best;
  }
  int32_t chart_vertex(int32_t f, const Eigen::Vector3d& w) const { return map.base.faces[3 * f + chart_corner(f, w)]; }

  // The image of original triangle t in space (the triangle through its
  // corners' base points): P's barycentrics in its plane and P's distance to it.
  bool in_space(int32_t t, const Vec3& P, Eigen::Vector3d& b, double& distance) const {
    const Vec3& a = base_point[map.original.faces[3 * t]];
    const Vec3 v0 = base_point[map.original.faces[3 * t + 1]] - a, v1 = base_point[map.original.faces[3 * t + 2]] - a;
    const Vec3 v2 = P - a;
    const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
    const double denom = d00 * d11 - d01 * d01;
    if (!(denom > 0)) return false;
    b[1] = (d11 * d20 - d01 * d21) / denom;
    b[2] = (d00 * d21 - d01 * d20) / denom;
    b[0] = 1.0 - b[1] - b[2];
    distance = (v2 - b[1] * v0 - b[2] * v1).norm();
    return true;
  }

  // Among the images of chart u near chart point p: the one whose plane holds
  // P's foot inside it and lies nearest to P (best); the image holding p in
  // the chart best (in_chart.point: the answer in a gap between chord
  // triangles); and, among the images holding p in the chart, the best in
  // space (in_chart.held: the answer when there is one, see locate()).
  struct InChart {
    SurfacePoint point;
    double score = -INFINITY;
    // Among the images that hold p in the chart, the best in space (with its
    // chart barycentrics): where chart images tile, the chart answers, which
    // keeps the inverse map injective there; where they overlap (the forward
    // map folded in this chart), space picks among them.
    SurfacePoint held;
    double held_distance = INFINITY, held_score = -INFINITY;
    int held_rank = 3;  // 0: the triangle's own chart, 1: another chart's ring, 2: outside a ring
  };

  // Whether an image at distance d holding P with barycentric score s in space
  // beats the best so far: inside beats outside; among the inside, nearer
  // beats farther, and at the same distance (P on a corner or an edge) the
  // one holding P more firmly.
  static bool better_in_space(double s, double d, double best_s, double best_d, double scale) {
    const bool inside = s >= kInside, best_inside = best_s >= kInside;
    const bool tie = std::abs(d - best_d) <= kInPlane * scale;
    return (inside && (!best_inside || (!tie && d < best_d) || (tie && s > best_s))) ||
           (!inside && !best_inside && s > best_s);
  }

  bool search(int32_t u, const Vec2& p, const Vec3& P, bool whole_chart, SurfacePoint& best, double& best_distance,
              double& best_score, InChart& in_chart) const {
    const VertexChart& chart = chart_images(u);
    if (chart.images.empty()) return false;
    bool done = false;
    auto consider = [&](const Image& im) {
      const Eigen::Vector3d b2 = im.barycentric(p);
      if (b2.minCoeff() > in_chart.score) in_chart.point = {im.triangle, b2}, in_chart.score = b2.minCoeff();
      if (b2.minCoeff() < kChartReach) return;  // far off in the chart: across a chain, not a gap
      Eigen::Vector3d b;
      double d;
      if (!in_space(im.triangle, P, b, d)) return;
      const double score = b.minCoeff();
      const double scale = (P - base_point[map.original.faces[3 * im.triangle]]).norm();
      if (better_in_space(score, d, best_score, best_distance, scale))
        best = {im.triangle, b}, best_distance = d, best_score = score;
      // An image in its triangle's own chart beats one in another chart's
      // ring, which beats one reaching outside a ring.
      const int rank = im.canonical ? 0 : im.outer ? 2 : 1;
      if (b2.minCoeff() >= kInside &&
          (rank < in_chart.held_rank ||
           (rank == in_chart.held_rank &&
            better_in_space(score, d, in_chart.held_score, in_chart.held_distance, scale)))) {
        in_chart.held = {im.triangle, b2}, in_chart.held_distance = d, in_chart.held_score = score;
        in_chart.held_rank = rank;
      }
      // Strictly inside an image that lies in its base face's plane: final.
      if (score > -kInside && d <= kInPlane * scale) done = true;
    };
    if (whole_chart) {
      for (size_t k = 0; k < chart.images.size() && !done; ++k) consider(chart.images[k]);
    } else {
      const auto c = chart.cell(p);
      const size_t i = size_t(c[1]) * chart.grid + c[0];
      for (int32_t k = chart.cell_start[i]; k < chart.cell_start[i + 1] && !done; ++k)
        consider(chart.images[chart.cell_items[k]]);
    }
    return best_score >= kInside;
  }

  // The barycentrics of chart point p in triangle t's image in chart u, if the
  // image is there and its box covers p's cell.
  bool image_in_chart(int32_t u, const Vec2& p, int32_t t, Eigen::Vector3d& b) const {
    const VertexChart& chart = chart_images(u);
    if (chart.images.empty()) return false;
    const auto c = chart.cell(p);
    const size_t i = size_t(c[1]) * chart.grid + c[0];
    for (int32_t k = chart.cell_start[i]; k < chart.cell_start[i + 1]; ++k) {
      const Image& im = chart.images[chart.cell_items[k]];
      if (im.triangle != t) continue;
      b = im.barycentric(p);
      return true;
    }
    return false;
  }

  // The original triangles whose flat image or overlay piece holds (f, w)
  // strictly inside (by `margin` in barycentrics).
  std::vector<int32_t> holders(int32_t f, Eigen::Vector3d w, double margin) const {
    w /= w.sum();
    std::vector<int32_t> out;
    const FlatImages& fi = flat[f];
    for (const Image& im : fi.images)
      if (im.barycentric(Vec2(w[1], w[2])).minCoeff() > margin) out.push_back(im.triangle);
    for (int k = 0; k < 3; ++k) {
      const auto& z = face_in_chart[f][k];
      const Vec2 p(w[0] * z[0] + w[1] * z[1] + w[2] * z[2]);
      for (const PieceImage& im : pieces[size_t(map.base.faces[3 * f + k])].pieces)
        if (im.barycentric(p).minCoeff() > margin) out.push_back(im.triangle);
    }
    for (const auto& [u, z] : outer_charts[size_t(f)]) {
      const Vec2 p(w[0] * z[0] + w[1] * z[1] + w[2] * z[2]);
      for (const PieceImage& im : pieces[size_t(u)].pieces)
        if (im.barycentric(p).minCoeff() > margin) out.push_back(im.triangle);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  SurfacePoint locate(int32_t f, Eigen::Vector3d w) const {
    w = w.cwiseMax(0.0);
    w /= w.sum();
    const SurfacePoint point{f, w};
    // On a base vertex (the one corner with all the weight): its point.
    if (const int k = point.on_vertex(); k >= 0) return base_points[map.base.faces[3 * f + k]];
    {  // The common case: inside an image that lies in f itself.
      const FlatImages& fi = flat[f];
      if (!fi.images.empty()) {
        const Vec2 q(w[1], w[2]);
        const auto c = fi.cell(q);
        const size_t i = size_t(c[1]) * fi.grid + c[0];
        for (int32_t k = fi.cell_start[i]; k < fi.cell_start[i + 1]; ++k) {
          const Image& im = fi.images[fi.cell_items[k]];
          const Eigen::Vector3d b = im.barycentric(q);
          if (b.minCoeff() >= kInside) return {im.triangle, b.cwiseMax(0.0) / b.cwiseMax(0.0).sum()};
        }
      }
    }
    {  // The exact answer: the overlay piece that holds the point, in its chart.
      Holders held;
      for (int k = 0; k < 3; ++k) {
        const auto& z = face_in_chart[f][k];
        pieces[size_t(map.base.faces[3 * f + k])].holding(Vec2(w[0] * z[0] + w[1] * z[1] + w[2] * z[2]), held);
      }
      if (held.n == 0)
        for (const auto& [u, z] : outer_charts[size_t(f)])
          pieces[size_t(u)].holding(Vec2(w[0] * z[0] + w[1] * z[1] + w[2] * z[2]), held);
      // Pieces that meet hold their common side alike; pieces that give one
      // point two places overlap (beside a triangle the overlay could not lay
      // out), and the charts' images answer there, as they do in a hole.
      bool agree = held.n > 0 && held.n < Holders::kMax;
      if (held.n > 1 && agree) {
        const Vec3 at = held.best.position(map.original);
        for (int i = 0; i < held.n && agree; ++i)
          agree = (held.all[i].position(map.original) - at).norm() <= kSamePoint * original_diagonal;
      }
      if (agree) {
        SurfacePoint answer = held.best;
        answer.bary = answer.bary.cwiseMax(0.0);
        answer.bary /= answer.bary.sum();
        return answer;
      }
      ++outside_pieces;
    }
    const Vec3 P = point.position(map.base);
    SurfacePoint best;
    double distance = INFINITY, score = -INFINITY;
    InChart in_chart;
    auto chart_point = [&](int corner) {
      const auto& z = face_in_chart[f][corner];
      return Vec2(w[0] * z[0] + w[1] * z[1] + w[2] * z[2]);
    };
    // The charts of the corners that carry weight, heaviest first (ties: the
    // smaller id): a point on an edge only ever uses the charts of its ends.
    int order[3] = {0, 1, 2};
    const int32_t* t = map.base.faces + 3 * f;
    std::sort(order, order + 3, [&](int a, int b) { return w[a] != w[b] ? w[a] > w[b] : t[a] < t[b]; });
    // The heaviest corner's cell first; an answer that lies flat in its base
    // face is final. Otherwise the image nearest to P over all weighted
    // corners' cells (a point's triangles may reach past one corner's ring).
    bool flat = search(t[order[0]], chart_point(order[0]), P, false, best, distance, score, in_chart) &&
                distance <= kInPlane * (base.position(t[0]) - base.position(t[1])).norm();
    // Where a chart holds P (the heaviest corner's first, then the other
    // weighted corners'), that chart answers: it keeps the map injective.
    // The triangle a chart holds P in is placed differently in each corner's
    // chart (its corners lie in other base faces); answering in one chart
    // would jump where the heaviest corner changes and could turn small
    // triangles of a remesh over. So its barycentrics are blended over the
    // weighted corners' charts that place it near P, by the corners' weights
    // (faded out as P leaves the image in a chart): the answer moves
    // continuously across those lines, and along a base edge it depends only
    // on the edge's two ends, as from the face across it.
    auto held = [&] {
      SurfacePoint h = in_chart.held;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight = 0.0;
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector3d b;
        if (!(w[order[i]] > 0) || !image_in_chart(t[order[i]], chart_point(order[i]), h.face, b)) continue;
        const double fade = std::clamp((b.minCoeff() - kBlendReach) / -kBlendReach, 0.0, 1.0);
        sum += w[order[i]] * fade * b;
        weight += w[order[i]] * fade;
      }
      if (weight > 0) h.bary = sum / weight;
      h.bary = h.bary.cwiseMax(0.0);
      h.bary /= h.bary.sum();
      return h;
    };
    if (!flat && in_chart.held_rank == 0) return held();
    for (int i = 1; i < 3 && !flat; ++i)
      if (w[order[i]] > 0) search(t[order[i]], chart_point(order[i]), P, false, best, distance, score, in_chart);
    if (!flat && in_chart.held.face >= 0) return held();
    if (score < kInside && in_chart.score >= kInside) {
      // In a gap between chord triangles: the chart, where images tile, decides
      // (clamping onto the nearest chord would send many points to one edge).
      best = in_chart.point;
      score = in_chart.score;
    }
    if (score < kNearMiss) {  // near nothing in those cells: whole charts
      ++fallbacks;
      for (int i = 0; i < 3; ++i)
        if (w[order[i]] > 0) search(t[order[i]], chart_point(order[i]), P, true, best, distance, score, in_chart);
    }
    if (best.face < 0) best = nearest_anywhere(P);
    if (best.face >= 0) {
      best.bary = best.bary.cwiseMax(0.0);
      best.bary /= best.bary.sum();
    }
    return best;
  }

  // No chart holds an image near P (original triangles as large as the base
  // faces): the nearest image anywhere.
  SurfacePoint nearest_anywhere(const Vec3& P) const {
    ++fallbacks;
    return nearest_image(map, base_point, P);
  }
};

SurfacePoint nearest_image(const ForwardMap& m, const std::vector<Vec3>& base_point, const Vec3& P) {
  SurfacePoint best;
  double best_d = INFINITY;
  for (int64_t t = 0; t < m.original.num_faces; ++t) {
    const int32_t* tv = m.original.faces + 3 * t;
    if (m.vertex_face[tv[0]] < 0 || m.vertex_face[tv[1]] < 0 || m.vertex_face[tv[2]] < 0) continue;
    Eigen::Vector3d w;
    const double d = closest_on_triangle(P, base_point[tv[0]], base_point[tv[1]], base_point[tv[2]], w);
    if (d < best_d) best_d = d, best = {int32_t(t), w};
  }
  return best;
}

InverseMap::InverseMap(const ForwardMap& map, const Progress& progress, int threads)
    : impl_(std::make_unique<Impl>(map, progress, threads)) {}
InverseMap::~InverseMap() = default;
InverseMap::InverseMap(InverseMap&&) noexcept = default;

int InverseMap::threads() const { return impl_->threads; }

SurfacePoint InverseMap::locate(int32_t f, const Eigen::Vector3d& w) const {
  return impl_->locate(f, w);
}

Vec3 InverseMap::to_surface(int32_t f, const Eigen::Vector3d& w) const {
  SurfacePoint s = impl_->locate(f, w);
  if (s.face < 0) return Vec3::Constant(NAN);
  return s.position(impl_->map.original);
}

const SurfacePoint& InverseMap::base_vertex_point(int32_t j) const {
  return impl_->base_points[j];
}

std::vector<int32_t> InverseMap::patch_of_face() const {
  // The centroid of the face's image, in the chart of its first corner's base
  // face's nearest vertex; the base face around that vertex that holds it.
  const ForwardMap& m = impl_->map;
  std::vector<int32_t> patch(m.original.num_faces, -1);
  for (int64_t t = 0; t < m.original.num_faces; ++t) {
    const int32_t v0 = m.original.faces[3 * t], f0 = m.vertex_face[v0];
    if (f0 < 0) continue;
    patch[t] = f0;
    const int32_t u = impl_->chart_vertex(f0, Eigen::Vector3d(m.vertex_bary + 3 * v0));
    const VertexChart& chart = impl_->charts[u];
    Vec2 c = Vec2::Zero();
    bool placed = true;
    for (int k = 0; k < 3 && placed; ++k) {
      const int32_t v = m.original.faces[3 * t + k];
      Vec2 p;
      placed = chart.position(m.vertex_face[v], m.vertex_bary + 3 * v, p);
      c += p / 3.0;
    }
    if (!placed) continue;
    const Ring& ring = chart.ring();
    const std::vector<Vec2>& z = chart.z();
    const int n = int(ring.verts.size());
    double best = -INFINITY;
    for (size_t i = 0; i < ring.faces.size(); ++i) {
      Eigen::Vector3d b;
      if (barycentric(c, Vec2::Zero(), z[i], z[(i + 1) % n], b) && b.minCoeff() > best)
        best = b.minCoeff(), patch[t] = ring.faces[i];
    }
  }
  return patch;
}

BaseVertexLocation InverseMap::base_vertex_location(int32_t j) const {
  return impl_->base_location[j];
}

const ForwardMap& InverseMap::forward_map() const {
  return impl_->map;
}

const BaseCharts& InverseMap::base_charts() const {
  return impl_->base_charts;
}

const EdgeClassification& InverseMap::classification() const {
  return impl_->classification;
}

std::vector<int32_t> InverseMap::holders(int32_t f, const Eigen::Vector3d& w, double margin) const {
  return impl_->holders(f, w, margin);
}

const Overlay& InverseMap::overlay() const {
  return impl_->overlay;
}

int64_t InverseMap::outside_pieces() const {
  return impl_->outside_pieces.load();
}

int64_t InverseMap::fallbacks() const {
  return impl_->fallbacks.load();
}

int64_t InverseMap::images() const {
  int64_t n = 0;
  for (int32_t u = 0; u < int32_t(impl_->charts.size()); ++u) n += int64_t(impl_->chart_images(u).images.size());
  return n;
}

}  // namespace ecmaps
