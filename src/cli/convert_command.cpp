// lamina convert IN OUT.zarr: any volume lamina reads, written as OME-Zarr
// (NGFF 0.4) with a pyramid, streaming slab by slab (volume/zarr_writer.h).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "lamina/cli/commands.h"
#include "lamina/cli/progress_line.h"
#include "lamina/common/error.h"
#include "lamina/volume/zarr_writer.h"

namespace lamina::cli {

int convert_command(const std::vector<std::string>& args) {
  std::string input, output, compressor = "blosc-zstd";
  ConvertParams params;
  int memory_mb = 0;
  bool json = false, quiet = false;
  RawFlags raw;
  ArrayFlags array;
  FlagParser p("lamina convert");
  p.positional("IN", &input, true, "volume file lamina reads (any format, OME-Zarr and HDF5 included)");
  p.positional("OUT", &output, true, "the OME-Zarr folder to write (OUT.zarr; must not exist or be empty)");
  p.option("chunk", &params.chunk, "samples per chunk side (default 64)");
  p.option("compressor", &compressor, "blosc-zstd (default), blosc-lz4, zstd, zlib, gzip, lz4 or none");
  p.option("clevel", &params.clevel, "the compressor's level, 1 to 9 (default 5)");
  p.option("levels", &params.levels,
           "pyramid levels, full resolution included (default: halve until the largest side is at most 64)");
  p.option("memory", &memory_mb, "host memory in MB the conversion may take (default: no limit)");
  p.flag("json", &json, "one JSON line with what was written");
  p.flag("quiet", &quiet, "no progress line");
  add_raw_flags(p, raw);
  add_array_flags(p, array);
  if (!p.parse(args)) return 0;
  if (memory_mb < 0) throw_usage("--memory", "must be >= 0");
  if (params.levels < 0) throw_usage("--levels", "must be >= 0");
  params.compressor = parse_zarr_compressor(compressor, "--compressor");
  params.memory_mb = memory_mb;
  ProgressLineParams progress = terminal_progress_params(json);
  progress.enabled = progress.enabled && !quiet;
  ProgressLine line(progress);
  params.progress = line.function();
  ReadParams read = read_params(array, raw);
  read.memory_mb = memory_mb;
  const ConvertStats stats = convert_to_ome_zarr(input, raw_params(p, raw), read, output, params);
  if (json) {
    std::cout << nlohmann::json{{"input", input},        {"output", output},
                                {"levels", stats.levels}, {"chunks_written", stats.chunks_written},
                                {"bytes_written", stats.bytes_written}, {"max_slab_bytes", stats.max_slab_bytes}}
                     .dump()
              << "\n";
  } else {
    std::printf("%s: %d levels, %lld chunks, %lld bytes\n", output.c_str(), stats.levels,
                static_cast<long long>(stats.chunks_written), static_cast<long long>(stats.bytes_written));
  }
  return 0;
}

}  // namespace lamina::cli
