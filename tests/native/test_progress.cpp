// progress: a cancel is an exception that leaves no thread behind, whether it
// comes while a sort is shared out (common.h sort_polled) or while the parts
// of a level run on several threads (hierarchy.cpp, docs/DESIGN.md decision 14).
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "ecmaps/parameterize.h"
#include "meshes.h"

using namespace ecmaps;
using namespace ecmaps::test;

TEST(Progress, ACancelDuringASharedSortJoinsItsThreads) {
  std::vector<uint64_t> v(1 << 20);
  std::mt19937_64 rng(3);
  for (auto& x : v) x = rng();
  Progress progress;
  progress.callback = [](const char*, double) { return false; };
  // The first tick after the first run of the sort calls back (20 ms passed).
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_THROW(sort_polled(v, progress, "test", std::less<uint64_t>(), 2), CancelledError);
}

TEST(Progress, ACancelAtAnyMomentOfAThreadedRunStopsIt) {
  const OwnedMesh mesh = torus(160, 80);  // 25,600 faces: its first levels run in parts
  ParameterizeOptions o;
  o.target_faces = 300;
  o.threads = 2;
  const auto t0 = std::chrono::steady_clock::now();
  parameterize(mesh.view(), o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int k = 1; k <= 12; ++k) {
    const double when = total * k / 13.0;
    const auto start = std::chrono::steady_clock::now();
    Progress progress;
    progress.callback = [&](const char*, double) {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < when;
    };
    try {
      parameterize(mesh.view(), o, progress);
    } catch (const CancelledError&) {
      continue;  // stopped, and every thread joined (else terminate() ends the test run)
    }
  }
  SUCCEED();
}
