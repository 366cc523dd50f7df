// A minimal parallel-for over an index range, used by the CPU renderers and
// table builders. Work is split into contiguous chunks handed out dynamically,
// so rows of uneven cost (rays that miss the box) balance across threads.
#pragma once

#include <cstdint>
#include <functional>

namespace lamina {

// Number of worker threads to use: `requested` if > 0, else the hardware count.
int worker_count(int requested = 0);

// Calls body(i) for every i in [begin, end) on `threads` threads (0: all cores).
void parallel_for(int64_t begin, int64_t end, const std::function<void(int64_t)>& body,
                  int threads = 0, int64_t chunk = 1);

}  // namespace lamina
