// Frame times: the one summary every command, benchmark and test reports.
#pragma once

#include <chrono>
#include <utility>
#include <vector>

namespace lamina {

struct TimeSummary {
  double median = 0, min = 0, max = 0;
};

// Median (the mean of the middle two for an even count), min and max; all 0 for no times.
TimeSummary summarize_times(std::vector<double> times);
inline double median(std::vector<double> times) { return summarize_times(std::move(times)).median; }

// Milliseconds since `start` on the steady clock.
inline double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace lamina
