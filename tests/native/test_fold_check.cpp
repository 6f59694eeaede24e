// fold_check (docs/DESIGN.md decision 1): the exact check of every image
// reads the final arrays on every core, in fixed chunks; its counts, worst
// reading and folded faces are the same for any number of threads, on a map
// with folds planted in it.
#include <gtest/gtest.h>

#include <algorithm>

#include "ecmaps/fold_check.h"
#include "ecmaps/parameterize.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(FoldCheck, TheSameReadingForAnyNumberOfThreads) {
  const OwnedMesh m = torus(96, 48);  // 9216 faces: 16 chunks of 576
  ParameterizeOptions o;
  o.target_faces = 200;
  Parameterization p = parameterize(m.view(), o);
  // Swap the images of a few pairs of neighbouring vertices, spread over the
  // torus: the triangles around them turn over.
  for (int32_t v = 0; v + 1 < int32_t(p.vertex_face.size()); v += 997) {
    std::swap(p.vertex_face[v], p.vertex_face[v + 1]);
    for (int k = 0; k < 3; ++k) std::swap(p.vertex_bary[3 * v + k], p.vertex_bary[3 * (v + 1) + k]);
  }
  const MeshView base{p.base_vertices.data(), int64_t(p.base_vertices.size() / 3), p.base_faces.data(),
                      int64_t(p.base_faces.size() / 3)};
  const FoldCheck one = check_folds(m.view(), base, p.vertex_face.data(), p.vertex_bary.data(), {}, 1);
  ASSERT_GT(one.folded, 0);
  EXPECT_LT(one.worst, -kFoldTolerance);
  EXPECT_TRUE(std::is_sorted(one.folded_faces.begin(), one.folded_faces.end()));
  EXPECT_EQ(one.in_one_face + one.around_vertex + one.across_faces + one.unreached, m.faces());
  for (int threads : {2, 3}) {
    const FoldCheck c = check_folds(m.view(), base, p.vertex_face.data(), p.vertex_bary.data(), {}, threads);
    EXPECT_EQ(c.in_one_face, one.in_one_face) << threads << " threads";
    EXPECT_EQ(c.around_vertex, one.around_vertex) << threads << " threads";
    EXPECT_EQ(c.across_faces, one.across_faces) << threads << " threads";
    EXPECT_EQ(c.unreached, one.unreached) << threads << " threads";
    EXPECT_EQ(c.folded, one.folded) << threads << " threads";
    EXPECT_EQ(c.worst, one.worst) << threads << " threads";
    EXPECT_EQ(c.folded_faces, one.folded_faces) << threads << " threads";
  }
}
