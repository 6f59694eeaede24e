// loop_smooth: LoopLimit::influence, the shares by which one control point
// moves the limit points (read from its neighbourhood alone), against the
// limit of the whole mesh with that control point moved: the limit of the
// control mesh (smooth="limit") and of its refinement by 1 and 2 levels
// (smooth="refine").
#include <gtest/gtest.h>

#include <map>

#include "ecmaps/loop_smooth.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

namespace {

// Every vertex's shares, as influence() gives them, against the whole mesh's
// limit of a unit move of that control point along x (the limit is linear).
void expect_local_shares_are_the_whole_limits(const OwnedMesh& m, const LoopOptions& o, int levels, int fit_steps) {
  const LoopLimit limit(m.view(), o, levels, fit_steps);
  ASSERT_EQ(limit.faces().size(), m.F.size() << (2 * levels));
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

// The same at each refinement: 0 (the limit of the control mesh), 1 and 2,
// of the points themselves and of the control points fitted to them.
void expect_at_every_refinement(const OwnedMesh& m, const LoopOptions& o) {
  for (int fit_steps : {0, kLimitFitSteps, 2})
    for (int levels : {0, 1, 2}) {
      SCOPED_TRACE("refined " + std::to_string(levels) + " levels, " + std::to_string(fit_steps) + " fit steps");
      expect_local_shares_are_the_whole_limits(m, o, levels, fit_steps);
    }
}

}  // namespace

TEST(LoopLimit, InfluenceOnAClosedMesh) {
  expect_at_every_refinement(torus(12, 8), LoopOptions{});
}

// The refined limit is loop_subdivide's, point for point and face for face.
TEST(LoopLimit, RefinedLimitIsLoopSubdivide) {
  const OwnedMesh m = cylinder(10, 5);
  LoopOptions o;
  o.levels = 2, o.limit = true;
  o.creases.push_back({3, 13});
  o.corners = {3};
  const LoopResult whole = loop_subdivide(m.view(), o);
  const LoopLimit limit(m.view(), o, o.levels);
  EXPECT_EQ(limit.positions(m.V), whole.vertices);
  EXPECT_EQ(limit.faces(), whole.faces);
}

TEST(LoopLimit, InfluenceAtBoundariesCreasesAndCorners) {
  const OwnedMesh m = cylinder(10, 5);
  LoopOptions o;
  // A crease along one line of the cylinder, ending in a corner, and one
  // around its middle.
  for (int j = 0; j < 3; ++j) o.creases.push_back({j * 10 + 3, (j + 1) * 10 + 3});
  for (int i = 0; i < 10; ++i) o.creases.push_back({20 + i, 20 + (i + 1) % 10});
  o.corners = {33};
  expect_at_every_refinement(m, o);
}

TEST(LoopLimit, InfluenceOnIrregularValences) {
  expect_at_every_refinement(flat_fan(5, 3), LoopOptions{});  // a valence-5 centre, a border
  // Centres of valence 5 and 7 with their whole neighbourhood inside, three
  // rings from the border.
  expect_at_every_refinement(flat_fan(5, 6), LoopOptions{});
  expect_at_every_refinement(flat_fan(7, 6), LoopOptions{});
  expect_at_every_refinement(octahedron(), LoopOptions{});    // valence 4 everywhere
}

// Fitted, the control points are C = S + (S - L S) for the limit L of the
// control mesh itself (one step), and the limit given, refined or not, is C's.
TEST(LoopLimit, FittedLimitIsTheLimitOfOneStepBack) {
  const OwnedMesh m = cylinder(10, 5);
  LoopOptions o;
  o.creases.push_back({3, 13});
  o.corners = {3};
  const std::vector<double> S = m.V;
  const std::vector<double> LS = LoopLimit(m.view(), o, 0).positions(S);
  std::vector<double> C(S.size());
  for (size_t i = 0; i < S.size(); ++i) C[i] = 2 * S[i] - LS[i];
  for (int levels : {0, 1}) {
    const LoopLimit plain(m.view(), o, levels), fitted(m.view(), o, levels, 1);
    const std::vector<double> got = fitted.fitted(S), want = plain.positions(C), limit = fitted.positions(S);
    ASSERT_EQ(got.size(), C.size());
    for (size_t i = 0; i < C.size(); ++i) EXPECT_NEAR(got[i], C[i], 1e-12) << i;
    ASSERT_EQ(limit.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(limit[i], want[i], 1e-12) << "levels " << levels << ", " << i;
  }
  // And nearer the points than the limit of the points themselves, at the control vertices.
  const std::vector<double> again = LoopLimit(m.view(), o, 0, 1).positions(S);
  double before = 0, after = 0;
  for (size_t i = 0; i < S.size(); ++i) before += std::abs(LS[i] - S[i]), after += std::abs(again[i] - S[i]);
  EXPECT_LT(after, 0.5 * before);
}
