// `lamina render`'s progress line on stderr: "lamina: reading 42%", updated
// in place with a carriage return and ended with a newline, for each phase
// (common/progress.h) that is still running after a delay, so short ones
// print nothing. Off (no output at all) with --json and when stderr is not a
// terminal (a pipe or a file), so scripts see only what they asked for.
#pragma once

#include <chrono>
#include <iosfwd>
#include <string>

#include "lamina/common/progress.h"

namespace lamina::cli {

struct ProgressLineParams {
  bool enabled = false;
  double delay_s = 1.0;           // a phase shows once it has run this long
  std::ostream* out = nullptr;    // nullptr: std::cerr
};

// Whether stderr is a terminal, and the delay: LAMINA_PROGRESS_DELAY_MS
// where set (the tests show every phase with 0), else 1 s.
ProgressLineParams terminal_progress_params(bool json);

class ProgressLine {
 public:
  explicit ProgressLine(const ProgressLineParams& params);
  ~ProgressLine();  // ends a line left open (an error stopped a phase)
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // The function to hand to operations (empty when disabled); it refers to this line.
  ProgressFn function();
  void report(std::string_view phase, double fraction);

 private:
  void end_line();

  ProgressLineParams params_;
  std::string phase_;
  std::chrono::steady_clock::time_point started_;
  bool open_ = false;   // a line of this phase is on the terminal, not yet ended
  int percent_ = -1;    // the last percentage written
};

}  // namespace lamina::cli
