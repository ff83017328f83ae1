#pragma once
// A fork-join loop over [0, count) on worker threads with dynamic chunked scheduling, progress
// reported from the calling thread, and cooperative cancellation between items.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "liftoff/sweep.hpp"

namespace liftoff::detail {

/// Items per claim when SweepOptions::chunk is 0: about `claims` claims per worker, so that the
/// last ones balance the workers, and at most 1024 items.
inline std::size_t auto_chunk(std::size_t count, std::size_t workers, std::size_t claims = 256) {
  return std::clamp<std::size_t>(count / (workers * claims), 1, 1024);
}

/// Runs body(worker, item) for every item in [0, count) on `workers` threads and returns
/// true if every item ran, false if `cancel` (or an exception) stopped it between items.
/// `body` must not allocate shared state: each worker index owns its own resources.
/// Exceptions from body or progress stop every worker and are rethrown here after the join.
template <class Body>
bool parallel_for(std::size_t count, std::size_t workers, std::size_t chunk, const SweepOptions& options,
                  std::size_t progress_offset, std::size_t progress_total, Body&& body) {
  workers = std::max<std::size_t>(1, std::min(workers, count));
  if (chunk == 0) chunk = auto_chunk(count, workers);
  // A claim never needs more than every item; a larger chunk (up to SIZE_MAX) would wrap the
  // shared counter after a few claims and hand the same items out twice.
  chunk = std::min(chunk, count);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  // One flag for every reason to stop (user cancel, an exception), so workers test one load
  // besides the user's flag.
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex mutex;
  std::condition_variable finished_cv;
  std::size_t finished = 0;

  const auto cancelled = [&] {
    return stop.load(std::memory_order_relaxed) ||
           (options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed));
  };
  const auto work = [&](std::size_t worker) {
    try {
      while (!cancelled()) {
        const std::size_t begin = next.fetch_add(chunk, std::memory_order_relaxed);
        if (begin >= count) break;
        const std::size_t end = std::min(count, begin + chunk);
        std::size_t i = begin;
        for (; i < end && !cancelled(); ++i) body(worker, i);
        // Counted per chunk, not per item: a shared counter bumped per ~1 us case would contend.
        done.fetch_add(i - begin, std::memory_order_relaxed);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      stop.store(true);
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++finished;
    finished_cv.notify_all();
  };

  std::vector<std::thread> threads;
  threads.reserve(workers);
  for (std::size_t w = 0; w < workers; ++w) threads.emplace_back(work, w);

  // The calling thread only reports progress, so a callback (e.g. one that takes Python's GIL)
  // always runs on the caller's thread and never inside a worker.
  {
    std::unique_lock<std::mutex> lock(mutex);
    // Capped at 1e6 s: wait_for converts to integer clock ticks, and 1e300 s would overflow.
    const auto interval = std::chrono::duration<double>(std::min(options.progress_interval, 1e6));
    while (finished < workers) {
      finished_cv.wait_for(lock, interval, [&] { return finished == workers; });
      if (!options.progress || finished == workers) continue;
      lock.unlock();
      try {
        options.progress(progress_offset + done.load(), progress_total);
      } catch (...) {
        std::lock_guard<std::mutex> guard(mutex);
        if (!failure) failure = std::current_exception();
        stop.store(true);
      }
      lock.lock();
    }
  }
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  const bool complete = done.load() == count;
  if (options.progress) options.progress(progress_offset + done.load(), progress_total);
  return complete;
}

}  // namespace liftoff::detail
