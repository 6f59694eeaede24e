// Benchmarks of the core against meshoptimizer, on fandisk refined by three
// Loop levels (828,544 faces) down to 1000 faces (the figure the issue names).
//
//   ECMAPS_BENCH_OFF=path/to/fandisk.off ecmaps_bench [--benchmark_filter=...]
//
// scripts/bench_compare.py runs each benchmark in its own process, to read its
// peak memory, and puts them beside Blender's Decimate in docs/BENCHMARKS.md.
#include <benchmark/benchmark.h>
#include <meshoptimizer.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ecmaps/inverse_map.h"
#include "ecmaps/loop_smooth.h"
#include "ecmaps/parameterize.h"

namespace {

using namespace ecmaps;

struct Mesh {
  std::vector<double> V;
  std::vector<int32_t> F;
  MeshView view() const { return {V.data(), int64_t(V.size() / 3), F.data(), int64_t(F.size() / 3)}; }
};

Mesh read_off(const std::string& path) {
  std::ifstream in(path);
  std::string magic;
  int64_t nv, nf, ne;
  if (!(in >> magic >> nv >> nf >> ne) || magic != "OFF") throw std::runtime_error("not an OFF file: " + path);
  Mesh m;
  m.V.resize(3 * nv);
  for (auto& x : m.V) in >> x;
  for (int64_t f = 0; f < nf; ++f) {
    int k, a, b, c;
    in >> k >> a >> b >> c;
    m.F.insert(m.F.end(), {a, b, c});
  }
  return m;
}

const Mesh& refined_fandisk() {
  static Mesh mesh = [] {
    const char* path = std::getenv("ECMAPS_BENCH_OFF");
    Mesh base = read_off(path ? path : "data/fandisk.off");
    LoopOptions o;
    o.levels = 3;
    LoopResult r = loop_subdivide(base.view(), o);
    return Mesh{std::move(r.vertices), std::move(r.faces)};
  }();
  return mesh;
}

constexpr int64_t kTargetFaces = 1000;

void BM_Parameterize(benchmark::State& state) {
  const Mesh& m = refined_fandisk();
  ParameterizeOptions o;
  o.target_faces = kTargetFaces;
  int64_t faces = 0;
  for (auto _ : state) {
    Parameterization p = parameterize(m.view(), o);
    faces = p.stats.base_faces;
    benchmark::DoNotOptimize(p.vertex_bary.data());
  }
  state.counters["input_faces"] = double(m.F.size() / 3);
  state.counters["base_faces"] = double(faces);
}

void BM_MeshoptSimplify(benchmark::State& state) {
  const Mesh& m = refined_fandisk();
  std::vector<float> positions(m.V.begin(), m.V.end());
  std::vector<unsigned int> indices(m.F.begin(), m.F.end());
  std::vector<unsigned int> out(indices.size());
  size_t count = 0;
  for (auto _ : state) {
    float error = 0;
    count = meshopt_simplify(out.data(), indices.data(), indices.size(), positions.data(), m.V.size() / 3,
                             3 * sizeof(float), 3 * kTargetFaces, 1.0f, 0, &error);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["input_faces"] = double(m.F.size() / 3);
  state.counters["base_faces"] = double(count / 3);
}

// The refined fandisk's map onto a 1000-face base and its inverse, made once
// for the to_surface benchmarks.
struct Inverse {
  Parameterization p;
  std::unique_ptr<InverseMap> map;
  int32_t base_faces = 0;
};
const Inverse& inverse_fixture() {
  static Inverse fixture = [] {
    const Mesh& m = refined_fandisk();
    Inverse out;
    ParameterizeOptions o;
    o.target_faces = kTargetFaces;
    out.p = parameterize(m.view(), o);
    const int64_t nb = int64_t(out.p.base_vertex_origin.size());
    out.base_faces = int32_t(out.p.base_faces.size() / 3);
    out.map = std::make_unique<InverseMap>(ForwardMap{m.view(),
                                                      {out.p.base_vertices.data(), nb, out.p.base_faces.data(),
                                                       out.base_faces},
                                                      out.p.vertex_face.data(),
                                                      out.p.vertex_bary.data(),
                                                      out.p.base_vertex_origin.data()});
    return out;
  }();
  return fixture;
}

// to_surface throughput: random parameter points (the worst case for the
// caches), one core. Arg 1: locate only, without reading the surface.
void BM_ToSurface(benchmark::State& state) {
  const InverseMap& inverse = *inverse_fixture().map;
  const int32_t fb = inverse_fixture().base_faces;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int32_t> face(0, int32_t(fb - 1));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int kPoints = 1 << 16;
  std::vector<int32_t> faces(kPoints);
  std::vector<Eigen::Vector3d> bary(kPoints);
  for (int i = 0; i < kPoints; ++i) {
    double a = unit(rng), b = unit(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    faces[i] = face(rng), bary[i] = Eigen::Vector3d(a, b, 1 - a - b);
  }
  const bool locate_only = state.range(0) == 1;
  for (auto _ : state)
    for (int i = 0; i < kPoints; ++i)
      if (locate_only)
        benchmark::DoNotOptimize(inverse.locate(faces[i], bary[i]));
      else
        benchmark::DoNotOptimize(inverse.to_surface(faces[i], bary[i]));
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.counters["fallbacks"] = double(inverse.fallbacks());
}

// The access pattern of remeshing and attribute transfer: every base face's
// level-5 barycentric lattice (561 points), face after face.
void BM_ToSurfaceLattice(benchmark::State& state) {
  const InverseMap& inverse = *inverse_fixture().map;
  const int32_t fb = inverse_fixture().base_faces;
  const int n = 32;
  int64_t points = 0;
  for (auto _ : state)
    for (int32_t f = 0; f < fb; ++f)
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j, ++points)
          benchmark::DoNotOptimize(inverse.to_surface(f, Eigen::Vector3d(n - i - j, i, j) / double(n)));
  state.SetItemsProcessed(points);
}

}  // namespace

BENCHMARK(BM_ToSurfaceLattice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ToSurface)->Unit(benchmark::kMillisecond)->Arg(0)->Arg(1);
BENCHMARK(BM_Parameterize)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_MeshoptSimplify)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
