// lamina bench --iso: isosurface extraction against vtkFlyingEdges3D,
// vtkMarchingCubes and scikit-image in one run. The peers are Python
// (python3-vtk9, python3-skimage), so the sweep is benchmarks/isosurface_peers.py,
// started with this executable as the lamina it times; it prints the
// table and writes it to --out.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "lamina/bench/bench.h"
#include "lamina/cli/args.h"
#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/common/quote.h"

namespace lamina::cli {

int bench_iso_command(const std::vector<std::string>& args) {
  std::string out = "docs/bench/isosurface.md", script = "benchmarks/isosurface_peers.py";
  int runs = 5;
  bool iso = true, quick = false;
  FlagParser p("lamina bench --iso");
  p.flag("iso", &iso, "the isosurface benchmark: engine, aneurism, heptane and a 512^3 Marschner-Lobb");
  p.option("runs", &runs, "alternated runs per tool and volume; times are their medians (default 5)");
  p.flag("quick", &quick, "without the 512^3 Marschner-Lobb volume");
  p.option("out", &out, "the Markdown table's file (default docs/bench/isosurface.md)");
  p.option("script", &script, "the sweep (default benchmarks/isosurface_peers.py)");
  if (!p.parse(args)) return 0;
  if (runs < 1) throw_usage("--runs", "must be >= 1");
  struct stat info;
  if (stat(script.c_str(), &info) != 0)
    throw_bad_input(script, "not found (run from the repository's root, or give --script)");
  // This executable, by its path: the script starts it once per run.
  char self[4096] = {0};
  const ssize_t length = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (length <= 0) throw_bad_input("bench --iso", "cannot find this executable (/proc/self/exe)");
  std::string command = "/usr/bin/python3 " + bench::shell_quote(script) + " " + bench::shell_quote(self) +
                        " --runs " + std::to_string(runs) + " --out " + bench::shell_quote(out);
  if (quick) command += " --quick";
  std::cout << std::flush;
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status)) throw_bad_input(script, "could not be run");
  return WEXITSTATUS(status);
}

}  // namespace lamina::cli
