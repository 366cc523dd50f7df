#include "lamina/common/progress.h"

#include <algorithm>

namespace lamina {

ProgressCounter::ProgressCounter(const ProgressFn& fn, std::string phase, int64_t total)
    : fn_(fn), phase_(std::move(phase)), total_(std::max<int64_t>(total, 1)) {}

void ProgressCounter::start() {
  if (!fn_) return;
  std::lock_guard lock(report_);
  if (reported_ >= 0) return;
  reported_ = 0;
  fn_(phase_, 0.0);
}

void ProgressCounter::add(int64_t units) {
  if (!fn_) return;
  const int64_t done = std::min(done_.fetch_add(units) + units, total_);
  const int step = int(done * kSteps / total_);
  // Threads may finish out of order: the lock keeps the reports in order
  // and each step is reported once, by whoever reaches it first.
  std::lock_guard lock(report_);
  if (step <= reported_) return;
  reported_ = step;
  fn_(phase_, double(step) / kSteps);
}

}  // namespace lamina
