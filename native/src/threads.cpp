// threads: see threads.h.
#include "ecmaps/threads.h"

#include <exception>
#include <thread>
#include <vector>

namespace ecmaps {

int thread_count(int threads) {
  return threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
}

void run_on_threads(int n, const std::function<void(int)>& work, std::atomic<bool>& stop, const Progress& progress,
                    const char* stage) {
  if (n <= 1) {
    work(0);
    return;
  }
  std::atomic<int> finished{0};
  std::vector<std::exception_ptr> failed(n);
  std::vector<std::thread> threads;
  for (int w = 1; w < n; ++w)
    threads.emplace_back([&, w] {
      try {
        work(w);
      } catch (...) {
        failed[w] = std::current_exception();
        stop = true;
      }
      ++finished;
    });
  try {
    work(0);
    // The others may still be at work: wait polling, not blocked in join().
    while (finished.load() < n - 1) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      progress.tick(stage);
    }
  } catch (...) {
    stop = true;
    for (auto& t : threads) t.join();
    throw;
  }
  for (auto& t : threads) t.join();
  for (const auto& e : failed)
    if (e) std::rethrow_exception(e);
}

void for_chunks(int64_t count, int chunks, int threads, const Progress& progress, const char* stage,
                const std::function<void(int, int64_t, int64_t, const std::function<bool()>&)>& each) {
  chunks = int(std::max<int64_t>(1, std::min<int64_t>(chunks, count)));
  const int n = std::min(thread_count(threads), chunks);
  std::atomic<bool> stop{false};
  std::atomic<int> next{0};  // chunks are taken in turn: which thread runs one changes no result
  run_on_threads(
      n,
      [&](int worker) {
        // Thread 0 polls progress (a cancel throws there) and, like the others,
        // ends its chunk early once another thread has failed.
        const std::function<bool()> go_on = worker == 0 ? std::function<bool()>([&] {
          progress.poll(stage);
          return !stop.load(std::memory_order_relaxed);
        })
                                                        : std::function<bool()>([&] { return !stop.load(std::memory_order_relaxed); });
        for (int c; (c = next++) < chunks && !stop.load(std::memory_order_relaxed);)
          each(c, count * c / chunks, count * (c + 1) / chunks, go_on);
      },
      stop, progress, stage);
}

}  // namespace ecmaps
