// level_passes: one level of the hierarchy as named passes, the same for
// both schemes (paper §2.2; docs/DESIGN.md decisions 4, 13 and 14):
//
//   list     the level's candidates (edge collapse: every edge once; vertex
//            removal: every live vertex)
//   rank     each candidate's plan and priority (Scheme::plan, which only
//            reads), on every core, each thread filling its own slice of one
//            list; Scheme::ranked may then rescale them (MAPS' terms are
//            relative to the level's largest)
//   sort     by priority, then ids (Scheme::before): one order for any
//            number of threads
//   perform  in that order (Scheme::perform): a candidate whose lock is
//            taken (R_e) waits for the next level; it returns the seconds of
//            it that ran in parallel (edge collapse's parts; 0 for removal)
//
// A scheme gives Key (what is listed), Candidate (a planned candidate) and
// the five steps; hierarchy.cpp (edge collapse) and vertex_removal.cpp are
// the two.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>

#include "ecmaps/hierarchy.h"
#include "ecmaps/threads.h"

namespace ecmaps {

template <class Scheme>
LevelStats run_level_passes(Scheme& scheme, const CollapseMesh& mesh, const Progress& progress, int threads) {
  using Key = typename Scheme::Key;
  using Candidate = typename Scheme::Candidate;
  using Clock = std::chrono::steady_clock;
  LevelStats stats;
  const auto start = Clock::now();
  stats.faces_before = mesh.num_alive_faces();
  std::vector<Key> keys;
  scheme.list(keys, progress);
  const auto listed = Clock::now();
  // Each thread plans its own slice and counts its own refusals; the list is
  // compacted in place afterwards, so nothing depends on the thread count.
  const size_t slices = keys.size() < 4096 ? 1 : size_t(std::clamp(threads, 1, 8));
  std::vector<Candidate> ranked(keys.size());
  std::vector<char> planned(keys.size(), 0);
  std::vector<LevelStats> slice_stats(slices);
  std::atomic<bool> stop{false};
  auto rank_slice = [&](int worker) {
    const size_t p = size_t(worker);
    const size_t begin = keys.size() * p / slices, end = keys.size() * (p + 1) / slices;
    for (size_t i = begin; i < end && !stop.load(std::memory_order_relaxed); ++i) {
      if (p == 0) progress.poll("hierarchy");
      Refusal why = Refusal::None;
      if (scheme.plan(keys[i], ranked[i], why))
        planned[i] = 1;
      else
        ++slice_stats[p].refusals[int(why)];
    }
  };
  run_on_threads(int(slices), rank_slice, stop, progress, "hierarchy");
  size_t kept = 0;
  for (size_t i = 0; i < ranked.size(); ++i)
    if (planned[i]) ranked[kept++] = ranked[i];
  ranked.resize(kept);
  for (const LevelStats& s : slice_stats)
    for (int r = 0; r < int(Refusal::Count); ++r) stats.refusals[r] += s.refusals[r];
  stats.candidates = int64_t(keys.size());
  keys = {};  // ranked holds what is needed from here on
  scheme.ranked(ranked);
  const auto rated = Clock::now();
  sort_polled(
      ranked, progress, "hierarchy", [](const Candidate& x, const Candidate& y) { return Scheme::before(x, y); },
      threads);
  const auto sorted = Clock::now();
  const double in_parts = scheme.perform(ranked, stats, progress);
  stats.faces_after = mesh.num_alive_faces();
  const auto end = Clock::now();
  stats.seconds = seconds_between(start, end);
  const double performed = seconds_between(sorted, end);
  stats.phase_seconds = {seconds_between(start, listed), seconds_between(listed, rated),
                         seconds_between(rated, sorted), std::min(in_parts, performed),
                         std::max(0.0, performed - in_parts)};
  return stats;
}

}  // namespace ecmaps
