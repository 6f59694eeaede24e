// Tiny inline meshes for the native tests: tetrahedron, octahedron, a flat fan,
// an open cylinder and a torus, all counter-clockwise seen from outside.
#pragma once

#include <cmath>
#include <vector>

#include "ecmaps/common.h"

namespace ecmaps::test {

struct OwnedMesh {
  std::vector<double> V;
  std::vector<int32_t> F;
  MeshView view() const { return MeshView{V.data(), int64_t(V.size() / 3), F.data(), int64_t(F.size() / 3)}; }
  int64_t faces() const { return int64_t(F.size() / 3); }
};

inline OwnedMesh tetrahedron() {
  return {{1, 1, 1, -1, -1, 1, -1, 1, -1, 1, -1, -1}, {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2}};
}

inline OwnedMesh octahedron() {
  return {{1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1},
          {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5}};
}

// A flat disk: a centre vertex and `rings` rings of `sectors` vertices.
inline OwnedMesh flat_fan(int sectors = 8, int rings = 3) {
  OwnedMesh m;
  m.V = {0, 0, 0};
  for (int r = 1; r <= rings; ++r)
    for (int s = 0; s < sectors; ++s) {
      double a = 2 * M_PI * (s + 0.5 * (r % 2)) / sectors;
      m.V.insert(m.V.end(), {r * std::cos(a), r * std::sin(a), 0.0});
    }
  auto id = [&](int r, int s) { return r == 0 ? 0 : 1 + (r - 1) * sectors + (s % sectors + sectors) % sectors; };
  for (int s = 0; s < sectors; ++s) m.F.insert(m.F.end(), {0, id(1, s), id(1, s + 1)});
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < sectors; ++s) {
      int shift = r % 2;  // odd rings are rotated half a sector
      int a = id(r, s), b = id(r, s + 1), c = id(r + 1, s + shift), d = id(r + 1, s + 1 + shift);
      (void)d;
      m.F.insert(m.F.end(), {a, c, b});
      m.F.insert(m.F.end(), {b, c, id(r + 1, s + 1 + shift)});
    }
  return m;
}

// Open cylinder: `around` x `along` quads split into triangles, two boundary loops.
inline OwnedMesh cylinder(int around = 12, int along = 6) {
  OwnedMesh m;
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      double a = 2 * M_PI * i / around;
      m.V.insert(m.V.end(), {std::cos(a), std::sin(a), 2.0 * j / along});
    }
  auto id = [&](int i, int j) { return j * around + (i % around); };
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      m.F.insert(m.F.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.insert(m.F.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

inline OwnedMesh torus(int around = 24, int tube = 12, double R = 2.0, double r = 0.7) {
  OwnedMesh m;
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      double u = 2 * M_PI * i / around, v = 2 * M_PI * j / tube;
      m.V.insert(m.V.end(),
                 {(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return (i % around) * tube + (j % tube); };
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      m.F.insert(m.F.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.insert(m.F.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

}  // namespace ecmaps::test
