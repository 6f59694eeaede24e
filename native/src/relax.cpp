// relax: base vertices moved within their z^a charts (see relax.h).
#include "ecmaps/relax.h"

#include <chrono>
#include <cmath>

#include "ecmaps/flatten.h"

namespace ecmaps {
namespace {

double smallest_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto angle = [](const Vec3& p, const Vec3& q, const Vec3& r) {
    const Vec3 u = q - p, w = r - p;
    return std::atan2(u.cross(w).norm(), u.dot(w));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// The smallest angle of v's faces with v at p.
double fan_smallest_angle(const CollapseMesh& mesh, int32_t v, const Vec3& p) {
  double worst = M_PI;
  for (int32_t f : mesh.vertex_faces(v)) {
    const Face& t = mesh.face(f);
    auto pos = [&](int32_t x) { return x == v ? p : mesh.position(x); };
    worst = std::min(worst, smallest_angle(pos(t[0]), pos(t[1]), pos(t[2])));
  }
  return worst;
}

// The angles of v's faces at v, summed: 2 pi where the base is flat around v.
double angle_sum(const CollapseMesh& mesh, int32_t v) {
  double sum = 0.0;
  for (int32_t f : mesh.vertex_faces(v)) {
    const Face& t = mesh.face(f);
    const int k = corner_of(t, v);
    const Vec3 a = mesh.position(t[(k + 1) % 3]) - mesh.position(v), b = mesh.position(t[(k + 2) % 3]) - mesh.position(v);
    sum += std::atan2(a.cross(b).norm(), a.dot(b));
  }
  return sum;
}

// A base vertex at a tip (its fan a cone with an angle deficit over this, in
// radians) is where the base reaches out to an extremity: moving it towards
// its ring's centroid pulls the base, and every remesh of it, off the tip
// (elephant's remesh Hausdorff went from 0.74% to 2.3% of the diagonal).
// A saddle (an angle excess) has no such extremity, and the base keeps its
// caps beside saddles (cow: angles of 140-165 degrees by excesses of up to
// 2.5 radians): it moves, under the exact reading (relax_base).
constexpr double kMaxConeDeficit = 1.0;

}  // namespace

RelaxStats relax_base(CollapseMesh& mesh, SurfaceMap& map, double min_normal_cos, int passes,
                      double min_gain_degrees, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  RelaxStats stats;
  const double gain = min_gain_degrees * M_PI / 180.0;
  Ring ring;
  std::vector<Vec2> z;
  // A move is checked as the final map will be (fold_check.h): one that
  // folded an image there would cost parameterize a whole round. Off again
  // however relax ends (a cancel throws from poll).
  struct Exactly {
    SurfaceMap& map;
    explicit Exactly(SurfaceMap& m) : map(m) { map.read_exactly_everywhere(true); }
    ~Exactly() { map.read_exactly_everywhere(false); }
  } exactly(map);
  for (int pass = 0; pass < passes; ++pass) {
    int64_t moves = 0;
    for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
      progress.poll("relax");
      if (!mesh.vertex_alive(v) || map.kind(v) != VertexKind::Interior) continue;
      if (2 * M_PI - angle_sum(mesh, v) > kMaxConeDeficit) continue;  // a tip: stays
      if (!map.removal_chart(mesh, v, ring, z) || !ring.closed) continue;
      Vec2 c = Vec2::Zero();
      for (const Vec2& q : z) c += q;
      c /= double(z.size());
      Vec3 p;
      if (!map.relocation_point(mesh, v, ring, z, c, p)) continue;
      const double now = fan_smallest_angle(mesh, v, mesh.position(v));
      if (fan_smallest_angle(mesh, v, p) < now + gain) continue;
      if (map.try_relocate(mesh, v, c, min_normal_cos) == Refusal::None)
        ++moves;
      else
        ++stats.refused;
    }
    stats.moves += moves;
    progress.report("relax", double(pass + 1) / passes);
    if (moves == 0) break;
  }
  stats.seconds = seconds_between(start, std::chrono::steady_clock::now());
  return stats;
}

}  // namespace ecmaps
