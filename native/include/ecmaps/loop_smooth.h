// loop_smooth: Loop subdivision through OpenSubdiv (paper §4, Figs. 11-12).
// The only stage that includes OpenSubdiv.
//
//   topology refiner (Sdc::SCHEME_LOOP, boundaries EDGE_ONLY)
//   crease edges: infinitely sharp (sharpness 10); their ends at corners are corners
//   refine uniformly R levels, interpolate positions level by level
//   optionally move every vertex of the last level to its Loop limit position
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

struct LoopOptions {
  int levels = 1;                               // uniform refinement levels (0: none)
  bool limit = false;                           // replace positions by Loop limit positions
  std::vector<std::array<int32_t, 2>> creases;  // infinitely sharp edges (features)
  std::vector<int32_t> corners;                 // infinitely sharp vertices
};

struct LoopResult {
  std::vector<double> vertices;  // #V by 3
  std::vector<int32_t> faces;    // #F by 3
};

LoopResult loop_subdivide(const MeshView& mesh, const LoopOptions& options);

}  // namespace ecmaps
