// forward_map: the map as the inverse side reads it (paper §3). See forward_map.h.
#include "ecmaps/forward_map.h"

#include <cmath>

namespace ecmaps {

std::vector<Vec3> base_points_of_vertices(const ForwardMap& m) {
  std::vector<Vec3> out(m.original.num_vertices, Vec3::Constant(NAN));
  for (int64_t i = 0; i < m.original.num_vertices; ++i) {
    const SurfacePoint image = m.image(i);
    if (image.face >= 0) out[i] = image.position(m.base);
  }
  return out;
}

}  // namespace ecmaps
