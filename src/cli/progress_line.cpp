#include "lamina/cli/progress_line.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <iostream>


namespace lamina::cli {

ProgressLineParams terminal_progress_params(bool json) {
  ProgressLineParams params;
  params.enabled = !json && isatty(STDERR_FILENO) == 1;
  if (const char* delay = std::getenv("LAMINA_PROGRESS_DELAY_MS")) params.delay_s = std::atof(delay) / 1000.0;
  return params;
}

ProgressLine::ProgressLine(const ProgressLineParams& params) : params_(params) {
  if (!params_.out) params_.out = &std::cerr;
}

ProgressLine::~ProgressLine() { end_line(); }

ProgressFn ProgressLine::function() {
  if (!params_.enabled) return {};
  return [this](std::string_view phase, double fraction) { report(phase, fraction); };
}

void ProgressLine::end_line() {
  if (open_) *params_.out << "\n" << std::flush;
  open_ = false;
}

void ProgressLine::report(std::string_view phase, double fraction) {
  if (!params_.enabled) return;
  const auto now = std::chrono::steady_clock::now();
  if (phase != phase_ || (fraction == 0 && percent_ == 100)) {
    end_line();
    phase_ = phase;
    started_ = now;
    percent_ = -1;
  }
  const int percent = int(std::floor(100 * fraction));
  if (percent == percent_) return;
  // A phase done before the delay never shows.
  if (!open_ && std::chrono::duration<double>(now - started_).count() < params_.delay_s) return;
  *params_.out << "\rlamina: " << phase_ << " " << percent << "%" << std::flush;
  open_ = true;
  percent_ = percent;
  if (percent == 100) end_line();
}

}  // namespace lamina::cli
