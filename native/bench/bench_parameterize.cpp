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

// to_surface throughput: random parameter points over a 1000-face base of the
// refined fandisk, one core.
void BM_ToSurface(benchmark::State& state) {
  const Mesh& m = refined_fandisk();
  static Parameterization p = [&] {
    ParameterizeOptions o;
    o.target_faces = kTargetFaces;
    return parameterize(m.view(), o);
  }();
  const int64_t nb = int64_t(p.base_vertex_origin.size()), fb = int64_t(p.base_faces.size() / 3);
  ForwardMap fm{m.view(),
                {p.base_vertices.data(), nb, p.base_faces.data(), fb},
                p.vertex_face.data(),
                p.vertex_bary.data(),
                p.base_vertex_origin.data()};
  static InverseMap inverse(fm);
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
  for (auto _ : state)
    for (int i = 0; i < kPoints; ++i) benchmark::DoNotOptimize(inverse.to_surface(faces[i], bary[i]));
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.counters["fallbacks"] = double(inverse.fallbacks());
}

}  // namespace

BENCHMARK(BM_ToSurface)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Parameterize)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_MeshoptSimplify)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
