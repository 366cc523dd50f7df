#include "cli/commands.h"
#include "common/error.h"

namespace lamina::cli {

int bench_command(const std::vector<std::string>&) {
  throw_usage("bench", "this build has no bench command yet");
}

}  // namespace lamina::cli
