#pragma once
// Work items produced on worker threads and consumed in order on the calling thread: the import of many
// files (parsed in parallel, added to the dataset in file order) and the deflate of many chunks
// (compressed in parallel, written in chunk order). The results are the serial loop's, item for item:
// consume sees item i after items 0..i-1, and an exception from produce(i) reaches the caller when the
// serial loop would have thrown it (consuming i), not earlier; items after it are dropped unconsumed.

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace declash::io {

// produce(i) -> T runs on `threads` worker threads (inline when threads <= 1), at most `window` items
// ahead of the consumer, so memory holds at most window results; consume(i, T&&) runs on this thread.
template <class T, class Produce, class Consume>
void ordered_parallel(std::size_t count, int threads, std::size_t window, Produce&& produce, Consume&& consume) {
  if (threads <= 1 || count <= 1) {
    for (std::size_t i = 0; i < count; ++i) consume(i, produce(i));
    return;
  }
  window = std::max<std::size_t>(window, 1);
  struct Slot {
    std::optional<T> value;
    std::exception_ptr error;
    bool ready = false;
  };
  std::vector<Slot> slots(window);  // item i in slots[i % window]
  std::mutex mutex;
  std::condition_variable ready_changed, space_changed;
  std::size_t next = 0, consumed = 0;
  bool stop = false;

  auto work = [&] {
    while (true) {
      std::size_t i = 0;
      {
        std::unique_lock lock(mutex);
        space_changed.wait(lock, [&] { return stop || next == count || next < consumed + window; });
        if (stop || next == count) return;
        i = next++;
      }
      Slot result;
      try {
        result.value.emplace(produce(i));
      } catch (...) {
        result.error = std::current_exception();
      }
      result.ready = true;
      {
        std::lock_guard lock(mutex);
        slots[i % window] = std::move(result);
      }
      ready_changed.notify_all();
    }
  };
  // stops and joins the workers however this function leaves (a consume or produce exception included)
  struct Workers {
    std::vector<std::thread> threads;
    std::mutex& mutex;
    std::condition_variable& space_changed;
    bool& stop;
    ~Workers() {
      {
        std::lock_guard lock(mutex);
        stop = true;
      }
      space_changed.notify_all();
      for (std::thread& t : threads) t.join();
    }
  } workers{{}, mutex, space_changed, stop};
  for (int t = 0; t < threads; ++t) workers.threads.emplace_back(work);

  for (std::size_t i = 0; i < count; ++i) {
    Slot slot;
    {
      std::unique_lock lock(mutex);
      ready_changed.wait(lock, [&] { return slots[i % window].ready; });
      slot = std::move(slots[i % window]);
      slots[i % window] = Slot{};
      ++consumed;
    }
    space_changed.notify_all();
    if (slot.error) std::rethrow_exception(slot.error);
    consume(i, std::move(*slot.value));
  }
}

}  // namespace declash::io
