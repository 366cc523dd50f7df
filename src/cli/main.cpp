// lamina: command-line volume renderer. See README.md for the commands.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"

namespace {

constexpr const char* kUsage =
    "usage: lamina COMMAND [ARGS]\n"
    "  render [VOLUME]   render a volume (default: the built-in phantom) to a PNG\n"
    "  info VOLUME       dims, spacing, origin, directions, type, range, histogram\n"
    "  compare A B       error metrics between two PFM/PNG images (one JSON line)\n"
    "  histogram VOLUME  plot the histogram with the transfer function over it\n"
    "  bench             run time against error for every mode\n"
    "  presets FILE      the names of the presets a ParaView preset file holds\n"
    "Run 'lamina COMMAND --help' for a command's flags.\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  const std::string command = args.empty() ? "render" : args.front();
  if (!args.empty()) args.erase(args.begin());
  try {
    if (command == "render") return lamina::cli::render_command(args);
    if (command == "info") return lamina::cli::info_command(args);
    if (command == "compare") return lamina::cli::compare_command(args);
    if (command == "histogram") return lamina::cli::histogram_command(args);
    if (command == "bench") return lamina::cli::bench_command(args);
    if (command == "presets") return lamina::cli::presets_command(args);
    if (command == "--help" || command == "-h" || command == "help") {
      std::cout << kUsage;
      return 0;
    }
    std::cerr << "lamina: " << command << ": unknown command\n" << kUsage;
    return int(lamina::ErrorKind::usage);
  } catch (const lamina::Error& e) {
    std::cerr << "lamina: " << e.what() << "\n";
    return int(e.kind);
  } catch (const std::bad_alloc&) {
    std::cerr << "lamina: out of memory\n";
    return int(lamina::ErrorKind::bad_input);
  } catch (const std::exception& e) {
    std::cerr << "lamina: " << e.what() << "\n";
    return int(lamina::ErrorKind::bad_input);
  }
}
