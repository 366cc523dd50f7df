#include "lamina/common/timing.h"

#include <algorithm>

namespace lamina {

TimeSummary summarize_times(std::vector<double> times) {
  if (times.empty()) return {};
  std::sort(times.begin(), times.end());
  const size_t n = times.size();
  return {n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]), times.front(), times.back()};
}

}  // namespace lamina
