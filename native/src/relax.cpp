// relax: base vertices moved within their z^a charts, and improving edge flips (see relax.h).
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

// An inner base edge (a, c) is flipped to (b, d) when the two faces on the
// new diagonal have a smallest angle at least this much larger than the two
// on the old one: a cap (an angle of 120-165 degrees beside a short edge)
// then becomes two better faces. Measured on the six meshes at 300 base
// faces, level 3 (docs/BENCHMARKS.md, 2026-12-17): fandisk's one Loop-limit
// fold sat in a 9 / 150 / 22 degree cap. A gain of 10 degrees flips half as
// many (cow's mean smallest remesh angle 34.8 against 35.2).
constexpr double kFlipGainDegrees = 5.0;
// ... when no new face turns by more than 45 degrees from either old one
// (across a ridge a flip would cut the corner off the surface). At 20 and 30
// degrees cow kept more of its caps (mean smallest remesh angle 34.8 / 35.0
// against 35.2) and had more remesh folds (83 / 85 against 78) ...
const double kFlipNormalCos = std::cos(45.0 * M_PI / 180.0);
// ... and a and c keep at least 4 faces each (a base vertex of valence 3
// gathers remesh folds: cow's hold 0.87 folds per face, valence 6 and more 0.03).
constexpr size_t kFlipMinValence = 4;

double smallest_angle(const CollapseMesh& mesh, const Face& t) {
  return smallest_angle(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]));
}

// One sweep over the inner edges, face by face: the improving flips.
void flip_pass(CollapseMesh& mesh, SurfaceMap& map, const Progress& progress, RelaxStats& stats, int64_t& flips) {
  const double gain = kFlipGainDegrees * M_PI / 180.0;
  for (int32_t f = 0; f < mesh.num_face_slots(); ++f) {
    progress.poll("relax");
    for (int k = 0; k < 3 && mesh.face_alive(f); ++k) {
      const Face t = mesh.face(f);
      const int32_t a = t[k], c = t[(k + 1) % 3], b = t[(k + 2) % 3];
      int32_t two[2];
      if (map.constraints().has_edge(a, c) || mesh.shared_faces(a, c, two) != 2) continue;
      const int32_t g = two[0] == f ? two[1] : two[0];
      if (g < f) continue;  // each edge once, from its lower face
      if (mesh.vertex_faces(a).size() <= kFlipMinValence || mesh.vertex_faces(c).size() <= kFlipMinValence) continue;
      const Face& o = mesh.face(g);
      const int32_t d = o[(corner_of(o, a) + 1) % 3];
      const double before = std::min(smallest_angle(mesh, t), smallest_angle(mesh, o));
      const double after = std::min(smallest_angle(mesh, Face{a, d, b}), smallest_angle(mesh, Face{c, b, d}));
      if (!(after >= before + gain)) continue;
      if (map.try_flip(mesh, a, c, kFlipNormalCos) == Refusal::None)
        ++flips;
      else
        ++stats.flips_refused;
    }
  }
}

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
      if (!mesh.vertex_alive(v) || map.constraints().kind(v) != VertexKind::Interior) continue;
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
    int64_t flips = 0;
    flip_pass(mesh, map, progress, stats, flips);
    stats.moves += moves;
    stats.flips += flips;
    progress.report("relax", double(pass + 1) / passes);
    if (moves == 0 && flips == 0) break;
  }
  stats.seconds = seconds_between(start, std::chrono::steady_clock::now());
  return stats;
}

}  // namespace ecmaps
