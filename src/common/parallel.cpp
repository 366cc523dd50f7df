#include "lamina/common/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace lamina {

int worker_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(int64_t begin, int64_t end, const std::function<void(int64_t)>& body,
                  int threads, int64_t chunk) {
  if (end <= begin) return;
  chunk = std::max<int64_t>(1, chunk);
  const int count = std::min<int64_t>(worker_count(threads), (end - begin + chunk - 1) / chunk);
  std::atomic<int64_t> next{begin};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    try {
      for (int64_t start; (start = next.fetch_add(chunk)) < end;)
        for (int64_t i = start; i < std::min(end, start + chunk); ++i) body(i);
    } catch (...) {
      std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = end;
    }
  };
  if (count <= 1) {
    worker();
  } else {
    // The calling thread is one of the workers: one thread fewer to start.
    std::vector<std::thread> pool;
    for (int t = 1; t < count; ++t) pool.emplace_back(worker);
    worker();
    for (auto& thread : pool) thread.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace lamina
