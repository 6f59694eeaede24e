// Shared types of the EC-MAPS core: dense mesh arrays, the error types that the
// Python bindings translate, and the Progress hook through which long stages
// report and are cancelled.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace ecmaps {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Face = std::array<int32_t, 3>;

// The one spelling of "off" for an optional angle in the core (the feature
// angle, the corner angle): any negative value, written kOff. Python spells it
// None, the command line `off`, the Blender panel an unticked box
// (docs/DESIGN.md, "Options and their defaults").
constexpr double kOff = -1.0;
inline bool is_off(double angle_degrees) { return angle_degrees < 0; }

// #V by 3 row-major coordinates and #F by 3 vertex indices, borrowed from the
// caller (numpy arrays through pybind11) without copying.
struct MeshView {
  const double* vertices = nullptr;
  int64_t num_vertices = 0;
  const int32_t* faces = nullptr;
  int64_t num_faces = 0;

  Vec3 vertex(int64_t i) const { return Vec3(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]); }
  Face face(int64_t f) const { return {faces[3 * f], faces[3 * f + 1], faces[3 * f + 2]}; }
};

// Each vertex's faces, in face order: around[start[v] .. start[v + 1]).
struct VertexFaces {
  std::vector<int64_t> start;
  std::vector<int32_t> around;
  int64_t begin(int32_t v) const { return start[size_t(v)]; }
  int64_t end(int32_t v) const { return start[size_t(v) + 1]; }
};
// Items grouped by a key each: item i / stride is in group keys[i] (a
// negative key: in none), in item order within a group.
inline VertexFaces group_by(const int32_t* keys, int64_t count, int64_t num_groups, int stride = 1) {
  VertexFaces out;
  out.start.assign(size_t(num_groups) + 1, 0);
  for (int64_t i = 0; i < count; ++i)
    if (keys[i] >= 0) ++out.start[size_t(keys[i]) + 1];
  for (int64_t g = 0; g < num_groups; ++g) out.start[size_t(g) + 1] += out.start[size_t(g)];
  out.around.resize(size_t(out.start.back()));
  std::vector<int64_t> fill(out.start.begin(), out.start.end() - 1);
  for (int64_t i = 0; i < count; ++i)
    if (keys[i] >= 0) out.around[size_t(fill[size_t(keys[i])]++)] = int32_t(i / stride);
  return out;
}
inline VertexFaces vertex_faces(const int32_t* faces, int64_t num_faces, int64_t num_vertices) {
  return group_by(faces, 3 * num_faces, num_vertices, 3);
}

// The input is not a valid manifold triangle mesh; the message names the defect,
// its count and the first offending indices (Python: ValueError).
class InvalidMeshError : public std::runtime_error {
 public:
  explicit InvalidMeshError(const std::string& what) : std::runtime_error(what) {}
};

// The user cancelled through the progress callback (Python: ecmaps.CancelledError, a RuntimeError).
class CancelledError : public std::runtime_error {
 public:
  CancelledError() : std::runtime_error("cancelled by the progress callback") {}
};

// Seconds from one steady-clock reading to another (stage and phase times, progress).
inline double seconds_between(std::chrono::steady_clock::time_point from, std::chrono::steady_clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

// Progress and cancellation. report() calls back at once (between stages and
// levels); poll() is cheap enough for inner loops and calls back only when
// kPollSeconds have passed since the last call, so that a cancel is seen
// within that time whatever the stage. Returning false cancels the run
// (CancelledError). Only the calling thread may report, poll or tick.
struct Progress {
  static constexpr double kPollSeconds = 0.02;
  std::function<bool(const char* stage, double fraction)> callback;

  bool report(const char* stage, double fraction) const {
    last_ = std::chrono::steady_clock::now();
    fraction_ = fraction;
    if (callback && !callback(stage, fraction)) throw CancelledError();
    return true;
  }
  // For inner loops: the clock is read on every 64th call only.
  void poll(const char* stage, double fraction = -1.0) const {
    if (callback && (++calls_ & 63) == 0) tick(stage, fraction);
  }
  // For coarse steps (each a few milliseconds of work): the clock every call.
  void tick(const char* stage, double fraction = -1.0) const {
    if (!callback) return;
    const auto now = std::chrono::steady_clock::now();
    if (seconds_between(last_, now) >= kPollSeconds)
      report(stage, fraction >= 0 ? fraction : fraction_);
  }

 private:
  mutable std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  mutable uint64_t calls_ = 0;
  mutable double fraction_ = 0.0;  // the last fraction reported, for polls that know none
};

// std::sort in pieces, polling between them, so that sorting millions of
// items does not hold a cancel back: runs of 2^16 sorted, then merged in
// passes (the last merge, one pass over the data, is the longest wait). With
// threads > 1 the runs, and the merges of each pass, are shared out; `less`
// must be a total order, so the result is the same for any thread count.
template <typename T, typename Less = std::less<T>>
void sort_polled(std::vector<T>& v, const Progress& progress, const char* stage, Less less = Less(),
                 int threads = 1) {
  constexpr size_t kRun = size_t(1) << 16;
  const size_t n = v.size();
  // Calls piece(i) for i in [0, count), piece 0, threads, 2 threads ... here.
  auto share = [&](size_t count, const std::function<void(size_t)>& piece) {
    const size_t t = std::min<size_t>(std::max(threads, 1), std::max<size_t>(count, 1));
    std::vector<std::thread> others;
    for (size_t w = 1; w < t; ++w)
      others.emplace_back([&, w] {
        for (size_t i = w; i < count; i += t) piece(i);  // std::sort and inplace_merge do not throw
      });
    try {
      for (size_t i = 0; i < count; i += t) {
        piece(i);
        progress.tick(stage);
      }
    } catch (...) {  // a cancel: the others finish their pieces first (a thread may not die joinable)
      for (auto& o : others) o.join();
      throw;
    }
    for (auto& o : others) o.join();
    progress.tick(stage);
  };
  share((n + kRun - 1) / kRun,
        [&](size_t r) { std::sort(v.begin() + r * kRun, v.begin() + std::min(n, (r + 1) * kRun), less); });
  for (size_t width = kRun; width < n; width *= 2)
    share((n + 2 * width - 1) / (2 * width), [&](size_t k) {
      const size_t i = k * 2 * width;
      if (i + width < n)
        std::inplace_merge(v.begin() + i, v.begin() + i + width, v.begin() + std::min(n, i + 2 * width), less);
    });
}

// Sorts items whose order (operator<) starts with a vertex id, key(item) in
// [0, n): a counting sort by that id, then each vertex's few items sorted.
// The same order as std::sort of the whole list, in linear time and in cache
// (mesh checks of millions of faces spent most of their time in global sorts).
template <typename T, typename Key>
void sort_by_vertex(std::vector<T>& items, int64_t n, Key key, const Progress& progress, const char* stage) {
  std::vector<int64_t> start(size_t(n) + 1, 0);
  for (const T& item : items) ++start[size_t(key(item)) + 1];
  for (int64_t v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<T> out(items.size());
  std::vector<int64_t> fill(start.begin(), start.end() - 1);
  for (const T& item : items) out[size_t(fill[size_t(key(item))]++)] = item;
  for (int64_t v = 0; v < n; ++v) {
    if ((v & 0xffff) == 0) progress.poll(stage);
    std::sort(out.begin() + start[v], out.begin() + start[v + 1]);
  }
  items.swap(out);
}

}  // namespace ecmaps
