// lamina bench --large: flags, and one child process per case (bench/large.cpp).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "lamina/bench/bench.h"
#include "lamina/cli/args.h"
#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/common/quote.h"

namespace lamina::cli {

int bench_large_command(const std::vector<std::string>& args) {
  std::string cases = "2304x2304x64-u8,1024^3-u8,768^3-f32,1024^3-u8-gzip,1024^3-u8-zarr,1024^3-u8-zarr-paged", run,
              file, markdown;
  int frames = 3, gpu_memory_mb = 0, memory_mb = 0;
  bool shading = false, large = true;
  FlagParser p("lamina bench --large");
  p.flag("large", &large, "the large-volume benchmark");
  p.option("cases", &cases,
           "comma-separated: 2304x2304x64-u8, 1024^3-u8, 768^3-f32, 1024^3-u8-gzip, 1024^3-u8-zarr, "
           "1024^3-u8-zarr-paged (--memory 1024 --gpu-memory 384), 2048^3-u8 (default: all but 2048^3-u8, an 8 GiB "
           "temporary file rendered with --memory 4096 --gpu-memory 2048)");
  p.option("frames", &frames, "timed frames after the first (default 3)");
  p.option("gpu-memory", &gpu_memory_mb, "texture budget in MB for every case (default: each case's)");
  p.option("memory", &memory_mb, "host memory budget in MB for every case (default: each case's)");
  p.option("file", &file, "with --run: the case's file, already written (default: written and removed by the run)");
  p.option("markdown", &markdown,
           "also write the tables to this markdown file (docs/bench/large-volumes.md is this file), with the "
           "zarr cases on 4 ranks of lamina-mpi when it and mpirun are found");
  p.option("run", &run, "run one case in this process (what the sweep starts)");
  p.flag("shading", &shading, "with --run: shaded");
  if (!p.parse(args)) return 0;
  if (frames < 1) throw_usage("--frames", "must be >= 1");
  if (gpu_memory_mb < 0) throw_usage("--gpu-memory", "must be >= 0");
  if (memory_mb < 0) throw_usage("--memory", "must be >= 0");
  if (!run.empty()) {
    std::cout << bench::run_large_case(bench::find_large_case(run), {shading, frames, gpu_memory_mb, memory_mb, file})
              << std::endl;
    return 0;
  }

  std::string table = bench::large_table_header(), ranks_table;
  std::cout << table;
  // This executable, by its path: a shell started by popen would read its own /proc/self/exe.
  char self[4096] = {0};
  const ssize_t self_length = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (self_length <= 0) throw_gl("bench --large", "cannot find this executable (/proc/self/exe)");
  std::string list = cases;
  for (size_t at = 0; at <= list.size();) {
    const size_t comma = std::min(list.find(',', at), list.size());
    const std::string name = list.substr(at, comma - at);
    at = comma + 1;
    if (name.empty()) continue;
    // One file for both runs of the case, removed when they are done (or fail).
    const auto written = bench::write_synthetic_file(bench::find_large_case(name));
    for (bool shaded : {false, true}) {
      std::string command = bench::shell_quote(self);
      command += " bench --large --run ";
      command += bench::shell_quote(name);
      command += " --frames " + std::to_string(frames);
      if (shaded) command += " --shading";
      if (gpu_memory_mb > 0) command += " --gpu-memory " + std::to_string(gpu_memory_mb);
      if (memory_mb > 0) command += " --memory " + std::to_string(memory_mb);
      command += " --file " + bench::shell_quote(written->path);
      FILE* child = popen(command.c_str(), "r");
      if (!child) throw_gl("bench --large", "cannot start " + quote(command));
      std::string out;
      char buffer[4096];
      while (size_t n = fread(buffer, 1, sizeof(buffer), child)) out.append(buffer, n);
      const int status = pclose(child);
      const auto line = out.rfind('{');
      const bool ok = status == 0 && line != std::string::npos;
      const std::string row = bench::large_table_row(name, shaded, ok ? out.substr(line) : "", WEXITSTATUS(status));
      std::cout << row << std::flush;
      table += row;
    }
    if (!markdown.empty() && bench::find_large_case(name).zarr) ranks_table += bench::large_ranks_rows(name, written->path, self);
  }
  if (!markdown.empty()) bench::write_large_markdown(markdown, args, table, ranks_table);
  return 0;
}

}  // namespace lamina::cli
