// lamina bench: the flags of the benchmark harness (src/bench, bench.h),
// which does the sweep, the peers, the precision study and the report.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "lamina/bench/bench.h"
#include "lamina/cli/commands.h"
#include "lamina/common/error.h"

namespace lamina::cli {

namespace {

using bench::BenchView;

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, separator))
    if (!part.empty()) parts.push_back(part);
  return parts;
}

std::vector<double> parse_positive_list(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  for (const std::string& part : split(text, ',')) {
    const double v = parse_double(flag, part);
    if (!(v > 0) || !std::isfinite(v)) throw_usage(flag, "values must be finite and > 0");
    values.push_back(v);
  }
  if (values.empty()) throw_usage(flag, "expected a comma-separated list of numbers");
  return values;
}

BenchView parse_view(const std::string& flag, const std::string& text) {
  const std::vector<double> v = parse_list(flag, text, 2);
  return {v[0], v[1]};
}


std::string joined(const std::vector<std::string>& args) {
  std::string line = "lamina bench";
  for (const std::string& a : args) line += " " + a;
  return line;
}

}  // namespace

int bench_command(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--large") != args.end()) return bench_large_command(args);
  if (std::find(args.begin(), args.end(), "--iso") != args.end()) return bench_iso_command(args);
  bench::BenchParams b;
  bool quick = false, precision_only = false, no_peers = false, no_precision = false;
  std::string datasets, modes, densities, peer_densities;
  std::vector<bench::BenchView> views;
  FlagParser p("lamina bench");
  p.option("out", &b.out, "output folder for bench.csv, the plots, summary.md (default bench-results)");
  p.flag("quick", &quick, "a reduced sweep (engine, head and aneurism, one view, fewer densities): minutes");
  p.flag("precision", &precision_only, "only the framebuffer precision study");
  p.option("datasets", &datasets,
           "comma-separated: engine, head, aneurism, mri, tooth, chest, heptane, hydrogen, ironprot, "
           "phantom[:NAME] or a volume file (default engine,head,aneurism,mri)");
  p.option("modes", &modes, "comma-separated (default slice3d,slice3d+preintegrated,slice2d,splat,shear-warp)");
  p.option("densities", &densities,
           "samples per voxel, comma-separated (default and --quick: 0.25,0.5,0.75,1,1.25,1.5,2,4)");
  p.option("peer-densities", &peer_densities, "samples per voxel for the VTK peers (default 0.5,1,2,4)");
  p.option("view", [&](const std::string& v) { views.push_back(parse_view("--view", v)); },
           "AZ,EL: a view (azimuth, elevation in degrees); repeat for more (default 30,20 0,0 60,-30)");
  p.option("width", &b.width, "image width (default 512)");
  p.option("height", &b.height, "image height (default 512)");
  p.option("frames", &b.frames, "timed frames per point and round after one warm-up frame (default 5; --quick: 3)");
  p.option("rounds", &b.rounds,
           "sweeps of each view, one after the other; a point's time is the median of its rounds' medians "
           "(default 1; --quick: 3)");
  p.option("frame-budget-ms", &b.frame_budget_ms,
           "a slower warm-up frame gets fewer timed frames and, above 1 sample per voxel, ends the mode's sweep "
           "(default 0: none; --quick: 2000)");
  p.option("tf", &b.tf, "transfer function for every dataset (default: each dataset's preset)");
  p.option("backend", &b.backend, "GL context: egl, osmesa or auto");
  p.option("background", &b.background, "background R,G,B for the displayed-image error and the peers (default 0,0,0)");
  p.option("data-dir", &b.data_dir, "the test volumes (default data)");
  p.option("peer", &b.peer_script, "VTK peer script (default benchmarks/peers/vtk_peer.py)");
  p.flag("no-peers", &no_peers, "do not run the peers (VTK's and VolPack)");
  bool no_vtk_peers = false;
  p.flag("no-vtk-peers", &no_vtk_peers, "of the peers, run VolPack alone");
  p.flag("no-precision", &no_precision, "leave out the framebuffer precision study");
  bool large = false;
  p.flag("large", &large, "instead: volumes of 100 MB to 8 GiB through slice3d's paging (bench --large --help)");
  bool iso = false;
  p.flag("iso", &iso, "instead: isosurface extraction against VTK and scikit-image (bench --iso --help)");
  if (!p.parse(args)) return 0;

  if (b.width < 1 || b.width > 16384) throw_usage("--width", "expected 1..16384");
  if (b.height < 1 || b.height > 16384) throw_usage("--height", "expected 1..16384");
  if (quick && !p.given("frames")) b.frames = 3;
  if (quick && !p.given("rounds")) b.rounds = 3;
  if (b.frames < 1) throw_usage("--frames", "must be >= 1");
  if (b.rounds < 1 || b.rounds > 100) throw_usage("--rounds", "expected 1..100");
  if (!(b.frame_budget_ms >= 0)) throw_usage("--frame-budget-ms", "must be >= 0");
  if (quick && !p.given("frame-budget-ms")) b.frame_budget_ms = 2000;
  for (int k = 0; k < 3; ++k)
    if (b.background[k] < 0 || b.background[k] > 1) throw_usage("--background", "components must be in [0, 1]");
  parse_backend(b.backend, "--backend");
  b.datasets = split(datasets.empty() ? (quick ? "engine,head,aneurism" : "engine,head,aneurism,mri") : datasets, ',');
  b.modes = split(modes.empty() ? "slice3d,slice3d+preintegrated,slice2d,splat,shear-warp" : modes, ',');
  b.densities = parse_positive_list("--densities", densities.empty() ? "0.25,0.5,0.75,1,1.25,1.5,2,4"
                                                                      : densities);
  std::sort(b.densities.begin(), b.densities.end());   // the budget rule skips denser settings
  b.peer_densities = parse_positive_list(
      "--peer-densities", peer_densities.empty() ? (quick ? "1,2,4" : "0.5,1,2,4") : peer_densities);
  b.views = !views.empty() ? views
            : quick        ? std::vector<bench::BenchView>{{30, 20}}
                           : std::vector<bench::BenchView>{{30, 20}, {0, 0}, {60, -30}};
  b.peers = !no_peers && !precision_only;
  b.vtk_peers = !no_vtk_peers;
  b.precision = !no_precision;
  b.sweep = !precision_only;
  b.command_line = joined(args);
  for (const std::string& m : b.modes) bench::parse_mode_spec(m);  // bad --modes fail before any work
  bench::run_bench(b);
  return 0;
}

}  // namespace lamina::cli
