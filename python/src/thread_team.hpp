#pragma once
// A call's own threads for the direct check: fn(item, slot) for every item in [0, items), handed out in
// order from a shared counter to `threads` threads, the calling thread being slot 0. Plain std::threads,
// made and joined inside the call: nothing outlives it (a later fork, the HDF5 preflight's or a data
// loader's, finds no worker), and there is no scheduler to finalise (tbb::finalize cost about 0.7 ms a
// call). The first exception stops the handing out and is rethrown on the caller once all have joined.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace declash::python {

template <class Fn>
void run_on_threads(int threads, std::int64_t items, Fn&& fn) {
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&](int slot) {
    try {
      while (!stop.load(std::memory_order_relaxed)) {
        const std::int64_t k = next.fetch_add(1, std::memory_order_relaxed);
        if (k >= items) return;
        fn(k, slot);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      stop.store(true, std::memory_order_relaxed);
    }
  };
  const auto extra = static_cast<int>(std::min<std::int64_t>(std::max(threads, 1), std::max<std::int64_t>(items, 1)) - 1);
  std::vector<std::thread> team;
  team.reserve(static_cast<std::size_t>(extra));
  try {
    for (int slot = 1; slot <= extra; ++slot) team.emplace_back(work, slot);
  } catch (...) {  // a thread could not be made: stop the others, then report it
    stop.store(true);
    for (std::thread& t : team) t.join();
    throw;
  }
  work(0);
  for (std::thread& t : team) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace declash::python
