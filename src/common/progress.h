// Progress of long operations (GL-free). An operation that passes over many
// bytes or layers takes a ProgressFn in its params and reports, from the work
// itself, the fraction of its phase done; the viewer draws it as a progress
// bar, `lamina render` as a line on a terminal's stderr.
//
// A ProgressFn may throw (the viewer cancels a load that way): the exception
// leaves the operation as any error does.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace lamina {

// phase: what is being done ("reading", "brick ranges", "coarse level",
// "uploading"); fraction: how much of it, in [0, 1].
using ProgressFn = std::function<void(std::string_view phase, double fraction)>;

// Counts the units of one phase's work (bytes, layers) from any number of
// threads and reports the fraction done to `fn`: never decreasing, at most
// about kSteps times, and 1 exactly once, when every unit is done. With no
// `fn` it does nothing.
class ProgressCounter {
 public:
  static constexpr int kSteps = 200;
  ProgressCounter(const ProgressFn& fn, std::string phase, int64_t total);
  // Reports 0 (the phase has begun).
  void start();
  // `units` more are done.
  void add(int64_t units);

 private:
  const ProgressFn& fn_;
  std::string phase_;
  int64_t total_;
  std::atomic<int64_t> done_{0};
  std::mutex report_;
  int reported_ = -1;  // the last step reported
};

}  // namespace lamina
