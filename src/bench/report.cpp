// What lamina bench writes: bench.csv, one gnuplot PNG per dataset and
// view, the target check against the VTK peers and summary.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "lamina/bench/bench.h"
#include "lamina/common/error.h"

namespace lamina::bench {

namespace fs = std::filesystem;

namespace {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string number(double v, const char* format = "%.6g") {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "nan";
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

// Points grouped by (dataset, view), in the order they were measured.
std::vector<std::vector<const BenchPoint*>> by_scene(const std::vector<BenchPoint>& points) {
  std::vector<std::vector<const BenchPoint*>> groups;
  std::map<std::string, size_t> index;
  for (const BenchPoint& p : points) {
    const std::string key = p.dataset + "|" + view_label(p.view);
    auto [it, inserted] = index.emplace(key, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(&p);
  }
  return groups;
}

std::vector<std::string> modes_of(const std::vector<const BenchPoint*>& scene) {
  std::vector<std::string> modes;
  for (const BenchPoint* p : scene)
    if (std::find(modes.begin(), modes.end(), p->mode) == modes.end()) modes.push_back(p->mode);
  return modes;
}

std::string plot_script(const std::vector<const BenchPoint*>& scene, const std::string& out) {
  const std::vector<std::string> modes = modes_of(scene);
  const bool peers = std::any_of(scene.begin(), scene.end(), [](const BenchPoint* p) { return p->is_peer(); });
  std::ostringstream s;
  s << "set terminal pngcairo size " << (peers ? 1200 : 700) << ",540 font 'sans,10'\n";
  s << "set output '" << out << "'\n";
  // One data block per mode: frame ms, RGBA RMSE, displayed RMSE, samples per voxel.
  for (size_t m = 0; m < modes.size(); ++m) {
    std::vector<const BenchPoint*> curve;
    for (const BenchPoint* p : scene)
      if (p->mode == modes[m]) curve.push_back(p);
    std::sort(curve.begin(), curve.end(),
              [](const BenchPoint* a, const BenchPoint* b) { return a->samples_per_voxel < b->samples_per_voxel; });
    s << "$m" << m << " << EOD\n";
    for (const BenchPoint* p : curve)
      s << number(p->ms.median) << " " << (p->error ? number(p->error->rmse) : "nan") << " "
        << number(p->displayed.rmse) << " " << number(p->samples_per_voxel) << "\n";
    s << "EOD\n";
  }
  const BenchPoint& first = *scene.front();
  // Both panels on the same axes, so the curves can be compared across them.
  double ms_lo = 1e300, ms_hi = 0, e_lo = 1e300, e_hi = 0;
  for (const BenchPoint* p : scene) {
    ms_lo = std::min(ms_lo, p->ms.median);
    ms_hi = std::max(ms_hi, p->ms.median);
    for (double e : {p->error ? p->error->rmse : p->displayed.rmse, p->displayed.rmse})
      if (e > 0) e_lo = std::min(e_lo, e), e_hi = std::max(e_hi, e);
  }
  if (ms_hi > 0 && e_hi > 0)
    s << "set xrange [" << number(ms_lo / 1.5) << ":" << number(ms_hi * 1.5) << "]\nset yrange [" << number(e_lo / 2)
      << ":" << number(e_hi * 2) << "]\n";
  s << "set logscale xy\nset grid xtics ytics mxtics mytics lc rgb '#dddddd'\nset format y '%.0e'\n";
  s << "set xlabel 'frame time, median (ms, log)'\nset ylabel 'RMSE against the reference (log)'\n";
  // Above the curves: every mode's error falls with time, so the top edge
  // holds only each curve's first, coarsest point, at its left end.
  s << "set key top center box opaque\n";
  const char* colours[] = {"#1f4fbf", "#2ca02c", "#9467bd", "#8c564b", "#d62728", "#ff7f0e", "#17becf"};
  auto curves = [&](int column, bool lamina_only) {
    std::string plot = "plot ";
    bool any = false;
    for (size_t m = 0; m < modes.size(); ++m) {
      const bool peer = modes[m].rfind("vtk-", 0) == 0 || modes[m] == "volpack";
      if (lamina_only && peer) continue;
      const std::string colour =
          peer ? (modes[m] == "vtk-gpu" ? "#d62728" : modes[m] == "volpack" ? "#17becf" : "#ff7f0e")
               : modes[m] == "shear-warp" ? "#e377c2"  // its own: the fifth default mode would repeat slice3d's
                                          : colours[m % 4];
      plot += std::string(any ? ", \\\n     " : "") + "$m" + std::to_string(m) + " using 1:" +
              std::to_string(column) + " with linespoints lw 2 pt " + (peer ? "6" : "7") + " ps 1.2 lc rgb '" +
              colour + "' title '" + modes[m] + "', \\\n     $m" + std::to_string(m) + " using 1:" +
              std::to_string(column) + ":(sprintf('%g', $4)) with labels offset 1.2,0.7 font 'sans,8' tc rgb '" +
              colour + "' notitle";
      any = true;
    }
    return plot + "\n";
  };
  const std::string title = first.dataset + ", " + view_label(first.view) + ", " + std::to_string(first.width) + "x" +
                            std::to_string(first.height) + " (labels: samples per voxel)";
  if (peers) {
    s << "set multiplot layout 1,2 title \"" << title << "\" noenhanced\n";
    s << "set title 'lamina: premultiplied RGBA before the background' noenhanced\n" << curves(2, true);
    s << "set title 'the picture as shown: 8-bit RGB over the background, lamina and VTK' noenhanced\n"
      << curves(3, false);
    s << "unset multiplot\n";
  } else {
    s << "set title \"" << title << "\\npremultiplied RGBA before the background\" noenhanced\n" << curves(2, true);
  }
  return s.str();
}

std::string machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return text;
}

// Splat against slice2d at the same samples per voxel (the
// same sample distance), one line per pair.
std::vector<std::string> splat_against_slice2d(const std::vector<BenchPoint>& points) {
  std::vector<std::string> lines;
  for (const BenchPoint& s : points) {
    if (s.mode != "splat" || !s.error) continue;
    for (const BenchPoint& t : points)
      if (t.mode == "slice2d" && t.error && t.dataset == s.dataset && t.view.azimuth == s.view.azimuth &&
          t.view.elevation == s.view.elevation && t.samples_per_voxel == s.samples_per_voxel)
        lines.push_back(s.dataset + " " + view_label(s.view) + " spv " + number(s.samples_per_voxel) +
                        ": splat RMSE " + number(s.error->rmse, "%.5f") + " in " + number(s.ms.median, "%.1f") +
                        " ms, slice2d RMSE " + number(t.error->rmse, "%.5f") + " in " + number(t.ms.median, "%.1f") +
                        " ms: " + (s.error->rmse <= t.error->rmse ? "no worse" : "worse"));
  }
  return lines;
}

}  // namespace

void write_bench_csv(const std::string& path, const std::vector<BenchPoint>& points) {
  std::ofstream out(path);
  out << "mode,dataset,view,azimuth,elevation,width,height,samples_per_voxel,sample_distance,slices,frames,"
         "frame_ms_median,frame_ms_min,frame_ms_max,rmse,psnr,max_abs,p99,displayed_rmse,displayed_psnr,"
         "displayed_max_abs,backend,gl_renderer,cpu_ms\n";
  for (const BenchPoint& p : points) {
    out << p.mode << "," << p.dataset << "," << view_label(p.view) << "," << number(p.view.azimuth) << ","
        << number(p.view.elevation) << "," << p.width << "," << p.height << "," << number(p.samples_per_voxel) << ","
        << number(p.sample_distance) << "," << (p.slices > 0 ? std::to_string(p.slices) : "") << "," << p.frames
        << "," << number(p.ms.median, "%.3f") << "," << number(p.ms.min, "%.3f") << "," << number(p.ms.max, "%.3f")
        << ",";
    if (p.error)
      out << number(p.error->rmse) << "," << number(p.error->psnr, "%.3f") << "," << number(p.error->max_abs) << ","
          << number(p.error->p99);
    else
      out << ",,,";
    out << "," << number(p.displayed.rmse) << "," << number(p.displayed.psnr, "%.3f") << ","
        << number(p.displayed.max_abs) << "," << csv_field(p.backend) << "," << csv_field(p.gl_renderer) << ","
        << (p.cpu_ms > 0 ? number(p.cpu_ms, "%.3f") : std::string()) << "\n";
  }
  if (!out) throw_bad_input(path, "cannot write the bench CSV");
}

std::vector<std::string> plot_bench(const std::string& dir, const std::vector<BenchPoint>& points) {
  std::vector<std::string> written;
  for (const auto& scene : by_scene(points)) {
    const std::string out =
        (fs::path(dir) / ("bench-" + scene.front()->dataset + "-" + view_label(scene.front()->view) + ".png")).string();
    const std::string script = plot_script(scene, out);
    std::ofstream((fs::path(dir) / (fs::path(out).stem().string() + ".gnuplot")).string()) << script;
    FILE* gnuplot = popen("gnuplot 2>/dev/null", "w");
    if (!gnuplot) {
      std::cerr << "lamina bench: warning: cannot start gnuplot; no plots (install gnuplot-nox)\n";
      return written;
    }
    std::fwrite(script.data(), 1, script.size(), gnuplot);
    if (pclose(gnuplot) != 0) {
      std::cerr << "lamina bench: warning: gnuplot failed on " << out << " (is gnuplot installed?)\n";
      continue;
    }
    written.push_back(out);
  }
  return written;
}

std::vector<TargetCheck> check_target(const std::vector<BenchPoint>& points) {
  std::vector<TargetCheck> checks;
  for (const auto& scene : by_scene(points)) {
    std::vector<const BenchPoint*> lamina, peers;
    for (const BenchPoint* p : scene) (p->is_peer() ? peers : lamina).push_back(p);
    if (peers.empty()) continue;
    TargetCheck c;
    c.dataset = scene.front()->dataset;
    c.view = scene.front()->view;
    c.peer_points = int(peers.size());
    const BenchPoint* best = peers.front();
    for (const BenchPoint* v : peers) {
      if (v->displayed.rmse < best->displayed.rmse) best = v;
      const bool beaten = std::any_of(lamina.begin(), lamina.end(), [&](const BenchPoint* l) {
        return l->displayed.rmse <= v->displayed.rmse && l->ms.median <= 0.5 * v->ms.median;
      });
      if (beaten) {
        ++c.peer_points_beaten;
      } else {
        c.unbeaten.push_back(v->mode + " spv " + number(v->samples_per_voxel) + " (RMSE " +
                             number(v->displayed.rmse, "%.4f") + ", " + number(v->ms.median, "%.1f") + " ms)");
      }
    }
    c.best_peer_rmse = best->displayed.rmse;
    c.best_peer_ms = best->ms.median;
    for (const BenchPoint* l : lamina)
      if (l->displayed.rmse <= c.best_peer_rmse && (c.lamina_ms_at_best == 0 || l->ms.median < c.lamina_ms_at_best))
        c.lamina_ms_at_best = l->ms.median;
    checks.push_back(c);
  }
  return checks;
}

std::vector<VolpackCheck> check_volpack(const std::vector<BenchPoint>& points) {
  std::vector<VolpackCheck> checks;
  for (const auto& scene : by_scene(points)) {
    const auto volpack = std::find_if(scene.begin(), scene.end(), [](const BenchPoint* p) { return p->mode == "volpack"; });
    if (volpack == scene.end()) continue;
    VolpackCheck c;
    c.dataset = (*volpack)->dataset;
    c.view = (*volpack)->view;
    c.volpack_rmse = (*volpack)->displayed.rmse;
    c.volpack_ms = (*volpack)->ms.median;
    c.volpack_cpu_ms = (*volpack)->cpu_ms;
    for (const BenchPoint* p : scene)
      if (p->mode == "shear-warp" && p->displayed.rmse <= c.volpack_rmse &&
          (c.shear_warp_ms == 0 || p->ms.median < c.shear_warp_ms)) {
        c.shear_warp_ms = p->ms.median;
        c.shear_warp_rmse = p->displayed.rmse;
        c.shear_warp_spv = p->samples_per_voxel;
        c.shear_warp_cpu_ms = p->cpu_ms;
      }
    checks.push_back(c);
  }
  return checks;
}

std::vector<SliceCheck> check_shear_warp_against_slice3d(const std::vector<BenchPoint>& points) {
  std::vector<SliceCheck> checks;
  for (const auto& scene : by_scene(points)) {
    const bool both = std::any_of(scene.begin(), scene.end(), [](const BenchPoint* p) { return p->mode == "slice3d"; }) &&
                      std::any_of(scene.begin(), scene.end(), [](const BenchPoint* p) { return p->mode == "shear-warp"; });
    if (!both) continue;
    for (const BenchPoint* v : scene) {
      if (v->mode.rfind("vtk-", 0) != 0) continue;
      SliceCheck c;
      c.dataset = v->dataset;
      c.view = v->view;
      c.peer = v->mode + " spv " + number(v->samples_per_voxel);
      c.peer_rmse = v->displayed.rmse;
      for (const BenchPoint* p : scene) {
        if (p->displayed.rmse > c.peer_rmse) continue;
        if (p->mode == "slice3d" && (c.slice3d_ms == 0 || p->ms.median < c.slice3d_ms)) {
          c.slice3d_ms = p->ms.median;
          c.slice3d_rmse = p->displayed.rmse;
        }
        if (p->mode == "shear-warp" && (c.shear_warp_ms == 0 || p->ms.median < c.shear_warp_ms)) {
          c.shear_warp_ms = p->ms.median;
          c.shear_warp_rmse = p->displayed.rmse;
        }
      }
      checks.push_back(c);
    }
  }
  return checks;
}

std::string slice_check_markdown(const std::vector<SliceCheck>& checks) {
  std::ostringstream s;
  s << "| dataset | view | VTK point (RMSE) | slice3d RMSE, ms | shear-warp RMSE, ms | shear-warp against slice3d |\n"
    << "|---|---|---|---|---|---|\n";
  auto point = [](double rmse, double ms) {
    return ms > 0 ? number(rmse, "%.4f") + ", " + number(ms, "%.1f") : std::string("none as accurate");
  };
  for (const SliceCheck& c : checks) {
    std::string verdict;
    if (c.shear_warp_ms == 0)
      verdict = "NO: no shear-warp point as accurate";
    else if (c.slice3d_ms == 0)
      verdict = "no slower (slice3d has no point as accurate)";
    else if (c.no_slower())
      verdict = "no slower: " + number(c.slice3d_ms / c.shear_warp_ms, "%.2f") + "x slice3d's rate";
    else
      verdict = "SLOWER by " + number(c.shear_warp_ms / c.slice3d_ms, "%.2f") + "x (" +
                number(c.shear_warp_ms - c.slice3d_ms, "%.1f") + " ms)";
    s << "| " << c.dataset << " | " << view_label(c.view) << " | " << c.peer << " (" << number(c.peer_rmse, "%.4f")
      << ") | " << point(c.slice3d_rmse, c.slice3d_ms) << " | " << point(c.shear_warp_rmse, c.shear_warp_ms) << " | "
      << verdict << " |\n";
  }
  return s.str();
}

std::string volpack_markdown(const std::vector<VolpackCheck>& checks) {
  std::ostringstream s;
  s << "| dataset | view | VolPack RMSE | VolPack ms (CPU ms) | shear-warp RMSE (spv) | shear-warp ms (CPU ms, all "
       "threads) | speed-up | CPU speed-up | target (>= 2x) |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  for (const VolpackCheck& c : checks)
    s << "| " << c.dataset << " | " << view_label(c.view) << " | " << number(c.volpack_rmse, "%.4f") << " | "
      << number(c.volpack_ms, "%.1f") << " (" << number(c.volpack_cpu_ms, "%.1f") << ") | "
      << (c.shear_warp_ms > 0 ? number(c.shear_warp_rmse, "%.4f") + " (" + number(c.shear_warp_spv) + ")"
                              : std::string("-"))
      << " | "
      << (c.shear_warp_ms > 0 ? number(c.shear_warp_ms, "%.1f") + " (" + number(c.shear_warp_cpu_ms, "%.1f") + ")"
                              : std::string("none as accurate"))
      << " | " << number(c.speedup(), "%.2f") << "x | " << number(c.cpu_speedup(), "%.2f") << "x | "
      << (c.passed() ? "PASS" : "FAIL") << " |\n";
  return s.str();
}

std::vector<EfficiencyPoint> merge_efficiency_rounds(const std::vector<EfficiencyPoint>& points) {
  std::vector<EfficiencyPoint> merged;
  std::vector<std::pair<std::vector<double>, std::vector<double>>> times;
  for (const EfficiencyPoint& p : points) {
    const auto it = std::find_if(merged.begin(), merged.end(), [&](const EfficiencyPoint& q) {
      return q.dataset == p.dataset && q.view.azimuth == p.view.azimuth && q.view.elevation == p.view.elevation;
    });
    if (it == merged.end()) {
      merged.push_back(p);
      times.push_back({{p.default_ms}, {p.unskipped_ms}});
      continue;
    }
    times[size_t(it - merged.begin())].first.push_back(p.default_ms);
    times[size_t(it - merged.begin())].second.push_back(p.unskipped_ms);
  }
  for (size_t i = 0; i < merged.size(); ++i) {
    merged[i].default_ms = summarize_times(times[i].first).median;
    merged[i].unskipped_ms = summarize_times(times[i].second).median;
  }
  return merged;
}

std::string efficiency_markdown(const std::vector<EfficiencyPoint>& points) {
  std::ostringstream s;
  s << "| dataset | view | default ms | default samples | M samples/s | skipping off ms | samples | M samples/s | "
       "efficiency | target 75% |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const EfficiencyPoint& p : points) {
    auto rate = [](int64_t samples, double ms) { return ms > 0 ? double(samples) / ms * 1e-3 : 0.0; };
    s << "| " << p.dataset << " | " << view_label(p.view) << " | " << number(p.default_ms, "%.1f") << " | "
      << number(double(p.default_samples) * 1e-6, "%.2f") << " M | "
      << number(rate(p.default_samples, p.default_ms), "%.1f") << " | " << number(p.unskipped_ms, "%.1f") << " | "
      << number(double(p.unskipped_samples) * 1e-6, "%.2f") << " M | "
      << number(rate(p.unskipped_samples, p.unskipped_ms), "%.1f") << " | "
      << number(100 * p.efficiency(), "%.1f") << "% | " << (p.passed() ? "PASS" : "FAIL") << " |\n";
  }
  return s.str();
}

std::string target_report(const std::vector<TargetCheck>& checks) {
  std::ostringstream s;
  for (const TargetCheck& c : checks) {
    s << "target " << c.dataset << " " << view_label(c.view) << ": " << c.peer_points_beaten << "/" << c.peer_points
      << " VTK points have a lamina point with no more error in at most half the time";
    for (const std::string& u : c.unbeaten) s << "; not: " << u;
    s << ". At VTK's best accuracy (RMSE " << number(c.best_peer_rmse, "%.4f") << " in "
      << number(c.best_peer_ms, "%.1f") << " ms) ";
    if (c.lamina_ms_at_best > 0)
      s << "lamina takes " << number(c.lamina_ms_at_best, "%.1f") << " ms: " << number(c.speedup_at_best(), "%.1f")
        << "x faster (target 3x).";
    else
      s << "no lamina point is as accurate.";
    s << " " << (c.passed() ? "PASS" : "FAIL") << "\n";
  }
  return s.str();
}

void write_summary(const std::string& path, const BenchSummary& summary, const std::vector<BenchPoint>& points,
                   const std::vector<BenchSkip>& skips, const std::vector<TargetCheck>& checks,
                   const std::vector<PrecisionRow>& precision, const std::vector<std::string>& plots) {
  const BenchParams& b = *summary.params;
  std::ofstream s(path);
  s << "# lamina bench\n\n";
  s << "- command: `" << b.command_line << "`\n";
  s << "- date: " << utc_now() << "; machine: " << machine() << "\n";
  if (!summary.gl_renderer.empty())
    s << "- lamina: " << summary.backend << " backend, GL_RENDERER " << summary.gl_renderer << "\n";
  s << "- image " << b.width << "x" << b.height << ", orthographic, " << b.frames
    << " timed frames per point after one warm-up (median; glFinish inside the timed interval)";
  if (b.rounds > 1)
    s << ", in " << b.rounds << " rounds of every mode and peer one after the other (the median of the rounds' medians)";
  s << "\n";
  s << "- sample distance = smallest voxel spacing / samples per voxel; volumes placed at the origin with identity "
       "axes\n";
  s << "- RMSE, PSNR, max, p99: premultiplied RGBA before the background against the reference renderer (SPEC 5). "
       "displayed RMSE: 8-bit RGB over the background (" << number(b.background.x) << "," << number(b.background.y)
    << "," << number(b.background.z) << ") against the reference over it, the measure shared with the VTK peers\n";
  s << "- total wall time " << number(summary.wall_seconds, "%.0f") << " s\n\n";
  if (!points.empty()) {
    s << "| dataset | view | mode | spv | d | slices | median ms | min ms | max ms | RMSE | PSNR | max abs | p99 | "
         "displayed RMSE |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const BenchPoint& p : points) {
      s << "| " << p.dataset << " | " << view_label(p.view) << " | " << p.mode << " | " << number(p.samples_per_voxel)
        << " | " << number(p.sample_distance, "%.4g") << " | " << (p.slices ? std::to_string(p.slices) : "") << " | "
        << number(p.ms.median, "%.1f") << " | " << number(p.ms.min, "%.1f") << " | " << number(p.ms.max, "%.1f")
        << " | ";
      if (p.error)
        s << number(p.error->rmse, "%.5f") << " | " << number(p.error->psnr, "%.2f") << " | "
          << number(p.error->max_abs, "%.4f") << " | " << number(p.error->p99, "%.4f");
      else
        s << " | | | ";
      s << " | " << number(p.displayed.rmse, "%.5f") << " |\n";
    }
    s << "\n";
  }
  if (!summary.reference_times.empty()) {
    s << "## Reference renders (computed once, cached in reference/)\n\n";
    for (const std::string& r : summary.reference_times) s << "- " << r << "\n";
    s << "\n";
  }
  if (!skips.empty()) {
    s << "## Skipped\n\n";
    for (const BenchSkip& k : skips) s << "- " << k.what << ": " << k.reason << "\n";
    s << "\n";
  }
  if (const std::vector<VolpackCheck> volpack = check_volpack(points); !volpack.empty()) {
    s << "## Shear-warp against VolPack\n\n"
         "VolPack: pre-classified, one sample per voxel slice, one core, opacity corrected as SPEC's; shear-warp: all "
         "cores. The fastest shear-warp point with no more displayed error than VolPack's image:\n\n"
      << volpack_markdown(volpack) << "\n";
    for (const std::string& line : summary.volpack_classify) s << "- VolPack classification " << line << "\n";
    for (const std::string& line : summary.shear_warp_tf_change) s << "- shear-warp " << line << "\n";
    s << "\n";
  }
  if (const std::vector<SliceCheck> slice = check_shear_warp_against_slice3d(points); !slice.empty()) {
    s << "## Shear-warp against slice3d at every VTK point\n\n"
         "At each VTK point's displayed error, the fastest slice3d and shear-warp points with no more error: "
         "shear-warp is no slower than slice3d, or the row says where and by how much.\n\n"
      << slice_check_markdown(slice) << "\n";
  }
  if (const std::vector<std::string> splat = splat_against_slice2d(points); !splat.empty()) {
    s << "## Splat against slice2d at the same sample distance\n\n";
    for (const std::string& line : splat) s << "- " << line << "\n";
    s << "\n";
  }
  if (!summary.efficiency.empty()) {
    s << "## Sample efficiency (slice3d)\n\n"
         "The default frame (empty-space skipping and early termination) against the same shader with both off, "
         "2 samples per voxel, the two frames alternated; samples counted in one more, untimed, frame per side. "
         "Target: the default frame's samples per second >= 75% of those without skipping.\n\n"
      << efficiency_markdown(summary.efficiency) << "\n";
  }
  s << "## Against the VTK peers\n\n";
  if (!checks.empty()) {
    s << "Target: for every VTK point a lamina point with no more error in at most half the time, and lamina at "
         "least 3x faster at VTK's best accuracy (displayed RMSE).\n\n";
    std::istringstream lines(target_report(checks));
    for (std::string line; std::getline(lines, line);) s << "- " << line << "\n";
  } else {
    s << "Not run: " << (summary.peers_note.empty() ? "no peer points" : summary.peers_note) << ".\n";
  }
  s << "\n";
  if (!plots.empty()) {
    s << "## Plots\n\n";
    for (const std::string& p : plots) s << "![" << fs::path(p).stem().string() << "](" << fs::path(p).filename().string()
                                         << ")\n";
    s << "\n";
  }
  if (!precision.empty()) s << "## Framebuffer precision\n\n" << precision_markdown(precision) << "\n";
  if (!s) throw_bad_input(path, "cannot write the summary");
}

}  // namespace lamina::bench
