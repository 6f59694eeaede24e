// flatten: the z^a conformal map of a 1-ring (paper §2.3). See flatten.h.
#include "ecmaps/flatten.h"

#include <cmath>

namespace ecmaps {

bool za_flatten(const Vec3& centre, const std::vector<Vec3>& ring, bool closed, std::array<int, 2> chain_split,
                std::vector<Vec2>& z, bool open_as_is) {
  const int n = int(ring.size());
  const int nfaces = closed ? n : n - 1;
  z.assign(n, Vec2::Zero());
  if (nfaces < 1) return false;
  // Per thread, keeping their capacity: a collapse flattens two rings.
  thread_local std::vector<double> theta, radius, scale;
  theta.resize(nfaces);
  radius.resize(n);
  double rmax = 0;
  for (int i = 0; i < n; ++i) {
    radius[i] = (ring[i] - centre).norm();
    rmax = std::max(rmax, radius[i]);
  }
  if (!(rmax > 0)) return false;
  double total = 0;
  for (int i = 0; i < nfaces; ++i) {
    Vec3 u = ring[i] - centre, v = ring[(i + 1) % n] - centre;
    theta[i] = std::atan2(u.cross(v).norm(), u.dot(v));
    total += theta[i];
  }
  if (!(total > 0)) return false;

  // Per-face angular scale: one for the whole ring, or one per chain sector.
  const double open_total = open_as_is ? std::min(total, 1.9 * M_PI) : M_PI;
  scale.assign(nfaces, (closed ? 2 * M_PI : open_total) / total);
  const bool split = closed && chain_split[0] >= 0 && chain_split[1] >= 0 && chain_split[0] != chain_split[1];
  if (split) {
    for (int s = 0; s < 2; ++s) {
      double sector = 0;
      for (int i = chain_split[s]; i != chain_split[1 - s]; i = (i + 1) % n) sector += theta[i];
      if (!(sector > 0)) return false;
      for (int i = chain_split[s]; i != chain_split[1 - s]; i = (i + 1) % n) scale[i] = M_PI / sector;
    }
  }
  const double a_radial = (closed ? 2 * M_PI : open_total) / total;
  const int first = split ? chain_split[0] : 0;
  double phi = 0;
  for (int k = 0; k < n; ++k) {
    int i = (first + k) % n;
    double r = std::pow(radius[i] / rmax, a_radial);
    z[i] = Vec2(r * std::cos(phi), r * std::sin(phi));
    if (k < nfaces) phi += scale[i] * theta[i];
  }
  return true;
}

}  // namespace ecmaps
