// libFuzzer target: bytes -> a small mesh, options and feature edges -> the
// whole pipeline with every invariant checked. A crash, a sanitizer report,
// a hang or an invariant failure (std::logic_error, abort) is a finding;
// InvalidMeshError is the expected answer to bad input; a refused mesh is then
// repaired (repair.h) and the repaired mesh must go through the pipeline too,
// unless repair itself refuses it.
//
//   first byte even: a raw mesh (vertex and face bytes as they come)
//   first byte odd:  a valid torus-like grid whose vertices the bytes perturb
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "ecmaps/backmap.h"
#include "ecmaps/edge_classification.h"
#include "ecmaps/inverse_map.h"
#include "ecmaps/parameterize.h"
#include "ecmaps/remesh.h"
#include "ecmaps/repair.h"

namespace {

struct Reader {
  const uint8_t* data;
  size_t size, pos = 0;
  uint8_t byte() { return pos < size ? data[pos++] : 0; }
  double coord() { return (int(byte()) - 128) / 16.0; }
};

void grid(Reader& r, std::vector<double>& V, std::vector<int32_t>& F) {
  const int a = 3 + r.byte() % 6, b = 3 + r.byte() % 6;
  for (int i = 0; i < a; ++i)
    for (int j = 0; j < b; ++j) {
      const double u = 2 * M_PI * i / a, v = 2 * M_PI * j / b;
      V.insert(V.end(), {(2 + std::cos(v)) * std::cos(u) + r.coord() / 64, (2 + std::cos(v)) * std::sin(u) + r.coord() / 64,
                         std::sin(v) + r.coord() / 64});
    }
  auto id = [&](int i, int j) { return (i % a) * b + (j % b); };
  const bool open = r.byte() & 1;  // cut the tube open: two boundary loops
  for (int i = 0; i < a - (open ? 1 : 0); ++i)
    for (int j = 0; j < b; ++j) {
      F.insert(F.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      F.insert(F.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

void raw(Reader& r, std::vector<double>& V, std::vector<int32_t>& F) {
  const int nv = r.byte() % 24, nf = r.byte() % 40;
  for (int i = 0; i < 3 * nv; ++i) V.push_back(r.coord());
  for (int i = 0; i < 3 * nf; ++i) F.push_back(int32_t(r.byte() % (nv + 2)) - 1);  // some out of range
}

}  // namespace

namespace {

// The whole pipeline on one mesh, every invariant checked (aborts on a finding).
void pipeline(const ecmaps::MeshView& mesh, const ecmaps::ParameterizeOptions& o, Reader& r) {
  using namespace ecmaps;
  Parameterization p = parameterize(mesh, o);
  // A folded input has images facing against their corners' normals before
  // any collapse: collapsing may not add to them.
  ParameterizeOptions identity = o;
  identity.target_faces = mesh.num_faces;
  const Parameterization start = parameterize(mesh, identity);
  if (p.stats.images_against_normals > start.stats.images_against_normals || p.stats.images_without_normal != 0)
    abort();
  for (int64_t i = 0; i < mesh.num_vertices; ++i) {
    if (p.vertex_face[i] < 0) continue;
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double w = p.vertex_bary[3 * i + k];
      if (!(w >= 0 && w <= 1)) abort();
      sum += w;
    }
    if (std::abs(sum - 1) > 1e-12) abort();
  }
  const int64_t nb = int64_t(p.base_vertex_origin.size()), fb = int64_t(p.base_faces.size() / 3);
  ForwardMap fm{mesh, {p.base_vertices.data(), nb, p.base_faces.data(), fb}, p.vertex_face.data(),
                p.vertex_bary.data(), p.base_vertex_origin.data()};
  InverseMap inverse(fm);
  for (int k = 0; k < 8 && fb > 0; ++k) {
    Eigen::Vector3d w(r.byte() + 1.0, r.byte(), r.byte());
    const int32_t face = int32_t(r.byte() % fb);
    const Vec3 x = inverse.to_surface(face, w / w.sum());
    if (!x.allFinite()) {
      fprintf(stderr, "to_surface found no image: %lld faces -> %lld base faces, face %d, w %g %g %g, levels %zu\n",
              (long long)mesh.num_faces, (long long)fb, face, w[0] / w.sum(), w[1] / w.sum(), w[2] / w.sum(),
              p.stats.levels.size());
      abort();
    }
  }
  EdgeClassification ec = classify_edges(fm);
  base_edge_curves(fm, ec, [&] {
    BackmapStats bs;
    return backmap(inverse, bs);
  }());
  Remesh rm = remesh(fm, inverse, 1 + r.byte() % 2, p.base_constraint_edges.data(),
                     int64_t(p.base_constraint_edges.size() / 2));
  if (int64_t(rm.faces.size() / 3) != fb * (rm.faces.size() / 3 / std::max<int64_t>(fb, 1))) abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ecmaps;
  Reader r{data, size};
  std::vector<double> V;
  std::vector<int32_t> F;
  if (r.byte() & 1) grid(r, V, F);
  else raw(r, V, F);
  MeshView mesh{V.data(), int64_t(V.size() / 3), F.data(), int64_t(F.size() / 3)};
  ParameterizeOptions o;
  o.target_faces = r.byte() % 64;
  o.debug_checks = true;  // every invariant after every collapse
  o.shape_weight = r.byte() / 64.0;
  if (r.byte() & 1) o.features.angle_degrees = r.byte() % 120;
  const int nfe = r.byte() % 4;
  for (int i = 0; i < nfe && mesh.num_vertices > 0; ++i)
    o.features.edges.push_back({int32_t(r.byte() % mesh.num_vertices), int32_t(r.byte() % mesh.num_vertices)});
  try {
    pipeline(mesh, o, r);
    return 0;
  } catch (const InvalidMeshError&) {
  }
  RepairedMesh fixed;
  try {
    RepairOptions ro;
    ro.merge_tolerance = (r.byte() % 4) * 1e-3;
    fixed = repair(mesh, ro);
  } catch (const InvalidMeshError&) {
    return 0;  // index range or NaN/Inf: not repairable
  }
  // Repair's own promises: every output vertex and corner comes from the input.
  for (size_t v = 0; v < fixed.source_vertex.size(); ++v)
    for (int c = 0; c < 3; ++c)
      if (fixed.vertices[3 * v + c] != V[3 * size_t(fixed.source_vertex[v]) + c]) abort();
  for (size_t f = 0; f < fixed.source_face.size(); ++f)
    if (fixed.source_face[f] < 0 || fixed.source_face[f] >= mesh.num_faces) abort();
  const MeshView mended{fixed.vertices.data(), int64_t(fixed.vertices.size() / 3), fixed.faces.data(),
                        int64_t(fixed.faces.size() / 3)};
  o.features.edges.clear();  // given on the input's vertex numbers
  try {
    pipeline(mended, o, r);
  } catch (const InvalidMeshError&) {
    // What repair cannot mend (a Moebius band, a fan it could not separate).
  }
  return 0;
}
