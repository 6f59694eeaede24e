// threads: work shared over the cores, with one result for any thread count.
// Only the calling thread polls progress (common.h); a cancel there, or any
// exception on another thread, stops the others and is rethrown here once
// they have ended (a joinable thread destroyed would end the process, which
// in Blender is the whole program).
#pragma once

#include <atomic>
#include <functional>

#include "ecmaps/common.h"

namespace ecmaps {

// threads = 0: every core; else at least 1.
int thread_count(int threads);

// Runs work(0) here and work(1 .. n-1) on threads of their own. `stop` is set
// when one fails or the run is cancelled; long work on the other threads
// should watch it. While waiting, this thread ticks progress under `stage`.
void run_on_threads(int n, const std::function<void(int)>& work, std::atomic<bool>& stop, const Progress& progress,
                    const char* stage);

// Items [0, count) cut into `chunks` ranges fixed by count and chunks alone,
// shared out over `threads`: each(chunk, begin, end, go_on) for every chunk,
// where go_on() polls progress on this thread and is false on the others once
// the run is stopping. Each chunk writing its own result, and the results
// joined in chunk order, give the same result for any thread count.
void for_chunks(int64_t count, int chunks, int threads, const Progress& progress, const char* stage,
                const std::function<void(int chunk, int64_t begin, int64_t end, const std::function<bool()>& go_on)>& each);

}  // namespace ecmaps
