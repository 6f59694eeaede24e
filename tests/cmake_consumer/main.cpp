// Parameterizes a subdivided octahedron through the public header alone and
// checks what a C++ user relies on: the target is met, every vertex is mapped
// with barycentrics that sum to 1. Exit code 0 on success.
#include <cmath>
#include <cstdio>
#include <map>

#include "ecmaps/parameterize.h"

int main() {
  // An octahedron, each face split 1:4 twice (128 faces), on the unit sphere.
  std::vector<double> V = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  std::vector<int32_t> F = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  for (int level = 0; level < 2; ++level) {
    std::map<std::pair<int32_t, int32_t>, int32_t> mid;
    auto midpoint = [&](int32_t a, int32_t b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      double p[3], n = 0;
      for (int k = 0; k < 3; ++k) p[k] = V[3 * a + k] + V[3 * b + k], n += p[k] * p[k];
      for (int k = 0; k < 3; ++k) V.push_back(p[k] / std::sqrt(n));
      return mid[key] = int32_t(V.size() / 3 - 1);
    };
    std::vector<int32_t> G;
    for (size_t f = 0; f < F.size(); f += 3) {
      int32_t a = F[f], b = F[f + 1], c = F[f + 2];
      int32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      G.insert(G.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    F = G;
  }
  ecmaps::MeshView mesh{V.data(), int64_t(V.size() / 3), F.data(), int64_t(F.size() / 3)};
  ecmaps::ParameterizeOptions options;
  options.target_faces = 16;
  ecmaps::Parameterization p = ecmaps::parameterize(mesh, options);
  const size_t base_faces = p.base_faces.size() / 3;
  bool ok = p.stats.target_reached && base_faces <= 16 && p.vertex_face.size() == V.size() / 3;
  for (size_t i = 0; ok && i < p.vertex_face.size(); ++i) {
    double sum = p.vertex_bary[3 * i] + p.vertex_bary[3 * i + 1] + p.vertex_bary[3 * i + 2];
    ok = p.vertex_face[i] >= 0 && size_t(p.vertex_face[i]) < base_faces && std::abs(sum - 1) < 1e-9;
  }
  std::printf("consumer: %zu faces -> %zu base faces: %s\n", F.size() / 3, base_faces, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
