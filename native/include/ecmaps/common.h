// Shared types of the EC-MAPS core: dense mesh arrays, the error types that the
// Python bindings translate, and the Progress hook through which long stages
// report and are cancelled.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ecmaps {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Face = std::array<int32_t, 3>;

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

// The input is not a valid manifold triangle mesh; the message names the defect,
// its count and the first offending indices (Python: ValueError).
class InvalidMeshError : public std::runtime_error {
 public:
  explicit InvalidMeshError(const std::string& what) : std::runtime_error(what) {}
};

// The user cancelled through the progress callback (Python: KeyboardInterrupt-like).
class CancelledError : public std::runtime_error {
 public:
  CancelledError() : std::runtime_error("cancelled by the progress callback") {}
};

// Progress and cancellation: the core calls report() between levels and every
// few thousand collapses. Returning false cancels the run (CancelledError).
struct Progress {
  std::function<bool(const char* stage, double fraction)> callback;
  bool report(const char* stage, double fraction) const {
    if (callback && !callback(stage, fraction)) throw CancelledError();
    return true;
  }
};

}  // namespace ecmaps
