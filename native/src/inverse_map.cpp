// inverse_map: parameter points back onto the original surface (paper §3).
// See inverse_map.h.
#include "ecmaps/inverse_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "ecmaps/backmap.h"
#include "ecmaps/flatten.h"
#include "ecmaps/mesh.h"

namespace ecmaps {
namespace {

constexpr double kInside = -1e-9;  // barycentric slack for "inside an image"

// An original triangle's image in a chart, kept as the affine map that takes a
// chart point to its barycentrics (b1, b2) = inverse * (p - origin).
struct Image {
  int32_t triangle;
  Vec2 origin;
  Eigen::Matrix2d inverse;
  Vec2 lo, hi;  // its box
  Eigen::Vector3d barycentric(const Vec2& p) const {
    const Vec2 b = inverse * (p - origin);
    return Eigen::Vector3d(1.0 - b.x() - b.y(), b.x(), b.y());
  }
};

// The z^a map of a base vertex's 1-ring (closed exactly: no seam), the images
// of the original triangles whose corners all lie in the ring's faces, and a
// uniform grid over the images' box.
struct VertexChart {
  Ring ring;
  std::vector<Vec2> z;
  std::vector<Image> images;
  int grid = 1;
  Vec2 lo = Vec2::Zero(), step = Vec2::Ones();
  std::vector<int32_t> cell_start, cell_items;

  // Chart position of a point of one of the ring's faces, or false.
  bool position(const MeshView& base, int32_t centre, int32_t f, const double* w, Vec2& out) const {
    auto it = std::find(ring.faces.begin(), ring.faces.end(), f);
    if (it == ring.faces.end()) return false;
    out = Vec2::Zero();
    for (int k = 0; k < 3; ++k) {
      const int32_t v = base.faces[3 * f + k];
      if (v != centre) out += w[k] * z[ring.index_of(v)];
    }
    return true;
  }
  std::array<int, 2> cell(const Vec2& p) const {
    return {std::clamp(int(std::floor((p.x() - lo.x()) / step.x())), 0, grid - 1),
            std::clamp(int(std::floor((p.y() - lo.y()) / step.y())), 0, grid - 1)};
  }
  void index() {
    grid = std::max(1, int(std::sqrt(double(images.size()))));
    Vec2 hi = Vec2::Constant(-INFINITY);
    lo = Vec2::Constant(INFINITY);
    for (const Image& im : images) lo = lo.cwiseMin(im.lo), hi = hi.cwiseMax(im.hi);
    if (images.empty()) lo = hi = Vec2::Zero();
    step = ((hi - lo) / double(grid)).cwiseMax(Vec2::Constant(1e-300));
    std::vector<int32_t> count(size_t(grid) * grid + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < images.size(); ++i) {
        const Image& im = images[i];
        auto a = cell(im.lo), b = cell(im.hi);
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x) {
            if (pass == 0) ++count[size_t(y) * grid + x + 1];
            else cell_items[count[size_t(y) * grid + x]++] = int32_t(i);
          }
      }
      if (pass == 0) {
        for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
        cell_start = count;
        cell_items.resize(count.back());
      } else {
        count = cell_start;
      }
    }
  }
};

}  // namespace

struct InverseMap::Impl {
  ForwardMap map;
  CollapseMesh base;
  std::vector<SurfacePoint> base_points;
  std::vector<VertexChart> charts;  // one per base vertex
  // For base face f and its corner k: f's three corners in corner k's chart.
  std::vector<std::array<std::array<Vec2, 3>, 3>> face_in_chart;
  mutable std::atomic<int64_t> fallbacks{0};

  explicit Impl(const ForwardMap& m) : map(m), base(m.base) {
    BackmapStats bs;
    base_points = backmap(m, bs);
    build();
  }

  void build() {
    const int64_t nb = map.base.num_vertices;
    std::vector<std::vector<int32_t>> faces_of(map.original.num_vertices), points_in(map.base.num_faces);
    for (int64_t t = 0; t < map.original.num_faces; ++t)
      for (int k = 0; k < 3; ++k) faces_of[map.original.faces[3 * t + k]].push_back(int32_t(t));
    for (int64_t i = 0; i < map.original.num_vertices; ++i)
      if (map.vertex_face[i] >= 0) points_in[map.vertex_face[i]].push_back(int32_t(i));
    charts.resize(nb);
    std::vector<int32_t> seen(map.original.num_faces, -1);
    std::vector<Vec3> ring_pos;
    for (int32_t u = 0; u < nb; ++u) {
      VertexChart& chart = charts[u];
      if (!base.vertex_alive(u) || !base.ring(u, chart.ring)) continue;
      ring_pos.clear();
      for (int32_t r : chart.ring.verts) ring_pos.push_back(base.position(r));
      if (!za_flatten(base.position(u), ring_pos, chart.ring.closed, {-1, -1}, chart.z, true)) continue;
      for (int32_t g : chart.ring.faces)
        for (int32_t q : points_in[g])
          for (int32_t t : faces_of[q]) {
            if (seen[t] == u) continue;
            seen[t] = u;
            Vec2 z[3];
            bool placed = true;
            for (int k = 0; k < 3 && placed; ++k) {
              const int32_t v = map.original.faces[3 * t + k];
              placed = chart.position(map.base, u, map.vertex_face[v], map.vertex_bary + 3 * v, z[k]);
            }
            // An image turned over by this chart's angle scaling (it faces the
            // right way in space) would cover other points: it is left out.
            if (!placed || !(orient2d(z[0], z[1], z[2]) > 0)) continue;
            Eigen::Matrix2d edges;
            edges << z[1] - z[0], z[2] - z[0];
            chart.images.push_back({t, z[0], edges.inverse(), z[0].cwiseMin(z[1]).cwiseMin(z[2]),
                                    z[0].cwiseMax(z[1]).cwiseMax(z[2])});
          }
      chart.index();
    }
    face_in_chart.resize(map.base.num_faces);
    for (int32_t f = 0; f < map.base.num_faces; ++f)
      for (int k = 0; k < 3; ++k) {
        const int32_t u = map.base.faces[3 * f + k];
        for (int c = 0; c < 3; ++c) {
          double w[3] = {0, 0, 0};
          w[c] = 1.0;
          if (!charts[u].position(map.base, u, f, w, face_in_chart[f][k][c])) face_in_chart[f][k][c] = Vec2::Zero();
        }
      }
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

  SurfacePoint locate(int32_t f, Eigen::Vector3d w) const {
    w = w.cwiseMax(0.0);
    w /= w.sum();
    const int k = chart_corner(f, w);
    const int32_t u = map.base.faces[3 * f + k];
    if (w.maxCoeff() >= 1.0 - 1e-12) return base_points[u];  // on a base vertex
    const VertexChart& chart = charts[u];
    SurfacePoint best;
    if (chart.images.empty()) return best;
    const auto& z = face_in_chart[f][k];
    const Vec2 p = w[0] * z[0] + w[1] * z[1] + w[2] * z[2];
    double score = -INFINITY;
    auto consider = [&](const Image& im) {
      const Eigen::Vector3d b = im.barycentric(p);
      if (b.minCoeff() > score) score = b.minCoeff(), best = {im.triangle, b};
    };
    const auto c = chart.cell(p);
    const size_t i = size_t(c[1]) * chart.grid + c[0];
    for (int32_t k = chart.cell_start[i]; k < chart.cell_start[i + 1] && score < kInside; ++k)
      consider(chart.images[chart.cell_items[k]]);
    if (score < kInside) {  // outside every image of its cell: the nearest one
      ++fallbacks;
      for (const Image& im : chart.images) consider(im);
    }
    best.bary = best.bary.cwiseMax(0.0);
    best.bary /= best.bary.sum();
    return best;
  }
};

InverseMap::InverseMap(const ForwardMap& map) : impl_(std::make_unique<Impl>(map)) {}
InverseMap::~InverseMap() = default;
InverseMap::InverseMap(InverseMap&&) noexcept = default;

SurfacePoint InverseMap::locate(int32_t f, const Eigen::Vector3d& w) const { return impl_->locate(f, w); }

Vec3 InverseMap::to_surface(int32_t f, const Eigen::Vector3d& w) const {
  SurfacePoint s = impl_->locate(f, w);
  if (s.face < 0) return Vec3::Constant(NAN);
  const MeshView& o = impl_->map.original;
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < 3; ++k) p += s.bary[k] * o.vertex(o.faces[3 * s.face + k]);
  return p;
}

const SurfacePoint& InverseMap::base_vertex_point(int32_t j) const { return impl_->base_points[j]; }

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
      placed = chart.position(m.base, u, m.vertex_face[v], m.vertex_bary + 3 * v, p);
      c += p / 3.0;
    }
    if (!placed) continue;
    const int n = int(chart.ring.verts.size());
    double best = -INFINITY;
    for (size_t i = 0; i < chart.ring.faces.size(); ++i) {
      Eigen::Vector3d b;
      if (barycentric(c, Vec2::Zero(), chart.z[i], chart.z[(i + 1) % n], b) && b.minCoeff() > best)
        best = b.minCoeff(), patch[t] = chart.ring.faces[i];
    }
  }
  return patch;
}

int64_t InverseMap::fallbacks() const { return impl_->fallbacks.load(); }

int64_t InverseMap::images() const {
  int64_t n = 0;
  for (const auto& c : impl_->charts) n += int64_t(c.images.size());
  return n;
}

}  // namespace ecmaps
