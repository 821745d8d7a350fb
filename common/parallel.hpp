// A minimal parallel loop on std::thread: indices are handed out one at a time, so uneven work
// balances, and the first exception stops the loop and is rethrown once every thread has joined.
// Callers that need deterministic output store results by index and combine them in order.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace hrcsim {

/// Calls body(i) for every i in [0, count) on `threads` threads (the caller's among them).
/// body returning false stops the loop early (no further indices are started).
template <class Body> void parallel_for(std::size_t count, int threads, Body body) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    while (!stop) {
      const std::size_t i = next++;
      if (i >= count)
        return;
      try {
        if (!body(i))
          stop = true;
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure)
          failure = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t)
    pool.emplace_back(work);
  work();
  for (auto& t : pool)
    t.join();
  if (failure)
    std::rethrow_exception(failure);
}

} // namespace hrcsim
