// loop_smooth: LoopLimit::influence, the shares by which one control point
// moves the limit points (read from its neighbourhood alone), against the
// limit of the whole mesh with that control point moved.
#include <gtest/gtest.h>

#include <map>

#include "ecmaps/loop_smooth.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

namespace {

// Every vertex's shares, as influence() gives them, against the whole mesh's
// limit of a unit move of that control point along x (the limit is linear).
void expect_local_shares_are_the_whole_limits(const OwnedMesh& m, const LoopOptions& o) {
  const LoopLimit limit(m.view(), o);
  const std::vector<double> at_rest = limit.positions(m.V);
  int checked = 0;
  for (int32_t v = 0; v < int32_t(m.V.size() / 3); ++v) {
    std::vector<double> moved = m.V;
    moved[3 * size_t(v)] += 1.0;
    const std::vector<double> after = limit.positions(moved);
    std::map<int32_t, double> whole;
    for (size_t u = 0; u < after.size() / 3; ++u) {
      const double share = after[3 * u] - at_rest[3 * u];
      if (std::abs(share) > 1e-12) whole[int32_t(u)] = share;
    }
    std::map<int32_t, double> local;
    for (const auto& [u, share] : limit.influence(v)) local[u] = share;
    ASSERT_EQ(local.size(), whole.size()) << "vertex " << v;
    for (const auto& [u, share] : whole) {
      ASSERT_TRUE(local.count(u)) << "vertex " << v << " misses " << u;
      EXPECT_NEAR(local[u], share, 1e-9) << "vertex " << v << ", point " << u;
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace

TEST(LoopLimit, InfluenceOnAClosedMesh) {
  expect_local_shares_are_the_whole_limits(torus(12, 8), LoopOptions{});
}

TEST(LoopLimit, InfluenceAtBoundariesCreasesAndCorners) {
  const OwnedMesh m = cylinder(10, 5);
  LoopOptions o;
  // A crease along one line of the cylinder, ending in a corner, and one
  // around its middle.
  for (int j = 0; j < 3; ++j) o.creases.push_back({j * 10 + 3, (j + 1) * 10 + 3});
  for (int i = 0; i < 10; ++i) o.creases.push_back({20 + i, 20 + (i + 1) % 10});
  o.corners = {33};
  expect_local_shares_are_the_whole_limits(m, o);
}

TEST(LoopLimit, InfluenceOnIrregularValences) {
  expect_local_shares_are_the_whole_limits(flat_fan(5, 3), LoopOptions{});  // a valence-5 centre, a border
  expect_local_shares_are_the_whole_limits(octahedron(), LoopOptions{});    // valence 4 everywhere
}
