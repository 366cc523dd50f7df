// lamina presets FILE: the presets a ParaView preset file holds.
#include <iostream>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina::cli {

namespace {

std::string_view kind(const TransferFunction& tf) {
  if (tf.categorical) return "categorical";
  return tf.opacities.empty() ? "colour map" : "transfer function";
}

}  // namespace

int presets_command(const std::vector<std::string>& args) {
  std::string path;
  bool verbose = false;
  FlagParser parser("lamina presets");
  parser.positional("FILE", &path, true, "ParaView preset JSON file (a list of presets, or one)");
  parser.flag("long", &verbose, "also print each preset's kind, colour space and point count, tab-separated");
  if (!parser.parse(args)) return 0;
  // One name a line, as --tf FILE:NAME takes it.
  for (const TransferFunction& tf : load_preset_collection(path)) {
    std::cout << escape_for_message(tf.name);
    if (verbose) {
      const size_t points = tf.categorical ? tf.indexed_colors.size() : tf.colors.size();
      std::cout << "\t" << kind(tf) << "\t" << color_space_name(tf.color_space) << "\t" << points;
    }
    std::cout << "\n";
  }
  return 0;
}

}  // namespace lamina::cli
