// quadric: Garland-Heckbert quadrics with constraint planes (paper §2.2).
#include "ecmaps/quadric.h"

#include <algorithm>

namespace ecmaps {

Quadric Quadric::plane(const Vec3& n, double d, double w) {
  Quadric q;
  q.a[0] = w * n.x() * n.x(), q.a[1] = w * n.x() * n.y(), q.a[2] = w * n.x() * n.z();
  q.a[3] = w * n.y() * n.y(), q.a[4] = w * n.y() * n.z(), q.a[5] = w * n.z() * n.z();
  q.b[0] = w * d * n.x(), q.b[1] = w * d * n.y(), q.b[2] = w * d * n.z();
  q.c = w * d * d;
  return q;
}

Quadric& Quadric::operator+=(const Quadric& q) {
  for (int i = 0; i < 6; ++i) a[i] += q.a[i];
  for (int i = 0; i < 3; ++i) b[i] += q.b[i];
  c += q.c;
  return *this;
}

double Quadric::error(const Vec3& p) const {
  const double x = p.x(), y = p.y(), z = p.z();
  double e = a[0] * x * x + 2 * a[1] * x * y + 2 * a[2] * x * z + a[3] * y * y + 2 * a[4] * y * z + a[5] * z * z +
             2 * (b[0] * x + b[1] * y + b[2] * z) + c;
  return std::max(e, 0.0);
}

double Quadric::best_ratio(const Vec3& p0, const Vec3& p1) const {
  // error(p0 + t d) = error(p0) + 2 t (A p0 + b).d + t^2 d^T A d
  const Vec3 d = p1 - p0;
  const Vec3 Ad(a[0] * d.x() + a[1] * d.y() + a[2] * d.z(), a[1] * d.x() + a[3] * d.y() + a[4] * d.z(),
                a[2] * d.x() + a[4] * d.y() + a[5] * d.z());
  const double dAd = d.dot(Ad);
  const double linear = p0.dot(Ad) + b[0] * d.x() + b[1] * d.y() + b[2] * d.z();
  if (!(dAd > 1e-300)) return 0.5;
  return std::clamp(-linear / dAd, 0.0, 1.0);
}

std::vector<Quadric> vertex_quadrics(const MeshView& m, const std::vector<std::vector<int32_t>>& cn,
                                     double constraint_weight, const Progress& progress) {
  std::vector<Quadric> q(m.num_vertices);
  // Faces of each directed edge, to orient the constraint planes.
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("quadric");
    Face t = m.face(f);
    Vec3 p[3] = {m.vertex(t[0]), m.vertex(t[1]), m.vertex(t[2])};
    Vec3 cross = (p[1] - p[0]).cross(p[2] - p[0]);
    double area2 = cross.norm();
    if (!(area2 > 0)) continue;
    Vec3 n = cross / area2;
    Quadric face = Quadric::plane(n, -n.dot(p[0]), 0.5 * area2);
    for (int k = 0; k < 3; ++k) q[t[k]] += face;
    for (int k = 0; k < 3; ++k) {
      int32_t u = t[k], v = t[(k + 1) % 3];
      if (std::find(cn[u].begin(), cn[u].end(), v) == cn[u].end()) continue;
      // Both faces of a feature edge add a plane: the pair pins the edge line.
      Vec3 e = p[(k + 1) % 3] - p[k];
      Vec3 pn = e.cross(n);
      double len = pn.norm();
      if (!(len > 0)) continue;
      pn /= len;
      Quadric edge = Quadric::plane(pn, -pn.dot(p[k]), constraint_weight * e.squaredNorm());
      q[u] += edge;
      q[v] += edge;
    }
  }
  return q;
}

}  // namespace ecmaps
