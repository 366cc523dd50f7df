// The sweep: every mode x sample density x dataset x view, timed and
// measured against the reference renderer; the VTK peers beside them when
// they can run; the framebuffer precision study. See bench.h.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <ctime>

#include "lamina/bench/bench.h"
#include "lamina/common/timing.h"
#include "lamina/volume/readers.h"
#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/reference/reference.h"
#include "lamina/render/renderer.h"
#include "lamina/volume/phantoms.h"

namespace lamina::bench {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// The volumes of data/ by short name, and the preset each one is shown with.
struct KnownDataset {
  const char* name;
  const char* file;
  const char* tf;
};
constexpr KnownDataset kKnownDatasets[] = {
    {"engine", "ct_engine_256x256x128_u8.vti", "default"},
    {"head", "ct_head_vtk_headsq_64x64x93_i16.nrrd", "default"},
    {"aneurism", "ct_aneurism_256x256x256_u8.vti", "default"},
    {"mri", "mri_head_t1_seg3d_160x232x160_u8.nii.gz", "mri"},
    {"tooth", "ct_tooth_103x94x161_u8.nrrd", "default"},
    {"chest", "ct_chest_lidc2_256x256x133_u8.vti", "default"},
    {"heptane", "sim_heptane_302x302x302_u8.nii.gz", "default"},
    {"hydrogen", "sim_hydrogen_orbital_64x64x64_f32.vti", "default"},
    {"ironprot", "sim_ironprot_68x68x68_u8.nrrd", "default"},
};

// A dataset for the sweep, or nothing (with a message) when its file is absent.
// Every volume is placed at the origin with identity axes: the bench measures
// speed and error, not placement, and VTK's peer knows no axis directions.
std::optional<BenchDataset> load_dataset(const BenchParams& params, const std::string& spec) {
  BenchDataset d;
  std::string tf_spec = "default";
  if (spec == "phantom" || spec.rfind("phantom:", 0) == 0) {
    const std::string phantom = spec == "phantom" ? "marschner-lobb" : spec.substr(8);
    d.name = spec == "phantom" ? "phantom" : phantom;
    d.volume = make_phantom(phantom);
  } else {
    std::string path = spec;
    d.name = fs::path(spec).stem().string();
    for (const KnownDataset& known : kKnownDatasets)
      if (spec == known.name) {
        path = (fs::path(params.data_dir) / known.file).string();
        d.name = known.name;
        tf_spec = known.tf;
      }
    if (!fs::exists(path)) {
      std::cerr << "lamina bench: skipping dataset " << spec << ": " << path << " not found\n";
      return std::nullopt;
    }
    d.volume = read_volume(path);
  }
  d.volume.origin = glm::dvec3(0.0);
  d.volume.direction = glm::dmat3(1.0);
  d.tf = resolve_transfer_function(params.tf.empty() ? tf_spec : params.tf, d.volume);
  return d;
}

// The PFM pair that caches a premultiplied RGBA image: the RGB over black is
// the premultiplied colour, and a second file holds alpha in every channel.
void write_rgba_pfm(const std::string& stem, const Image& image) {
  write_pfm(stem + ".pfm", image, glm::vec3(0.0f));
  Image alpha(image.width, image.height);
  for (size_t i = 0; i < image.pixels.size(); ++i) alpha.pixels[i] = glm::vec4(glm::vec3(image.pixels[i].w), 1.0f);
  write_pfm(stem + ".alpha.pfm", alpha, glm::vec3(0.0f));
}

std::optional<Image> read_rgba_pfm(const std::string& stem, int width, int height) {
  if (!fs::exists(stem + ".pfm") || !fs::exists(stem + ".alpha.pfm")) return std::nullopt;
  Image image = read_pfm(stem + ".pfm");
  const Image alpha = read_pfm(stem + ".alpha.pfm");
  if (image.width != width || image.height != height || alpha.width != width || alpha.height != height)
    return std::nullopt;
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i].w = alpha.pixels[i].x;
  return image;
}

// The reference image of a dataset and view: computed once, then read from
// DIR/reference/ (the name carries the dataset, transfer function, view and size).
Image reference_image(const BenchParams& params, const BenchDataset& d, const Camera& camera, const BenchView& view,
                      std::vector<std::string>& reference_times) {
  const fs::path dir = fs::path(params.out) / "reference";
  fs::create_directories(dir);
  const std::string stem = (dir / (d.name + "-" + d.tf.name + "-" + view_label(view) + "-" +
                                   std::to_string(camera.width) + "x" + std::to_string(camera.height)))
                               .string();
  if (std::optional<Image> cached = read_rgba_pfm(stem, camera.width, camera.height)) {
    std::cout << "reference " << d.name << " " << view_label(view) << ": cached " << stem << ".pfm\n";
    return *cached;
  }
  const auto start = Clock::now();
  const Image image = render_reference(d.volume, d.tf, camera);
  const double ms = milliseconds_since(start);
  write_rgba_pfm(stem, image);
  char line[256];
  std::snprintf(line, sizeof line, "%s %s: %.1f s (CPU, %d threads)", d.name.c_str(), view_label(view).c_str(),
                ms / 1000, worker_count());
  reference_times.push_back(line);
  std::cout << "reference " << line << "\n";
  return image;
}


// Frame time of one draw, finished: llvmpipe (and any GPU) may still be
// rendering when draw() returns, so Context::finish() is inside the timed interval.
std::string number_text(double ms) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", ms);
  return text;
}

double timed_frame(Context& context, VolumeRenderer& renderer, const Camera& camera, const RenderParams& params,
                   FrameStats& stats, std::vector<double>* cpu_ms = nullptr) {
  const auto start = Clock::now();
  const double cpu_start = process_cpu_ms();
  stats = renderer.draw(camera, params);
  context.finish();
  if (cpu_ms) cpu_ms->push_back(process_cpu_ms() - cpu_start);
  return milliseconds_since(start);
}

// Every density of one mode on one dataset and view. False when the mode
// cannot render this dataset with these settings (recorded as skipped).
bool bench_mode(const BenchParams& params, const BenchDataset& d, const ModeSpec& spec, VolumeRenderer& renderer,
                Context& context, const Camera& camera, const BenchView& view, const Image& reference,
                std::vector<BenchPoint>& points, std::vector<BenchSkip>& skips) {
  const double smallest_spacing = std::min({d.volume.spacing.x, d.volume.spacing.y, d.volume.spacing.z});
  for (double spv : params.densities) {
    RenderParams rp;
    rp.preintegrated = spec.preintegrated;
    rp.sample_distance = smallest_spacing / spv;
    FrameStats stats;
    std::vector<double> ms, cpu_ms;
    bool over_budget = false;
    double warm_up = 0;
    try {
      // Warm-up: shader compilation, table upload.
      warm_up = timed_frame(context, renderer, camera, rp, stats);
      int frames = params.frames;
      if (params.frame_budget_ms > 0 && warm_up > params.frame_budget_ms) {
        over_budget = true;
        frames = std::clamp(int(5 * params.frame_budget_ms / warm_up), 1, params.frames);
      }
      for (int f = 0; f < frames; ++f) ms.push_back(timed_frame(context, renderer, camera, rp, stats, &cpu_ms));
    } catch (const Error& e) {
      skips.push_back({spec.name + " on " + d.name, e.what()});
      std::cerr << "lamina bench: skipping " << spec.name << " on " << d.name << ": " << e.what() << "\n";
      return false;
    }
    const Image image = renderer.read_image();
    BenchPoint p;
    p.mode = spec.name;
    p.dataset = d.name;
    p.view = view;
    p.width = camera.width;
    p.height = camera.height;
    p.samples_per_voxel = spv;
    p.sample_distance = stats.sample_distance;
    p.slices = stats.slices;
    p.frames = int(ms.size());
    p.ms = summarize_times(ms);
    // The CPU modes' work; a GL frame's is llvmpipe's threads, counted elsewhere.
    if (spec.mode == RenderMode::shear_warp) p.cpu_ms = median(cpu_ms);
    p.error = compare_images(image, reference);
    p.displayed = displayed_error(image, reference, params.background);
    if (has_non_finite(image)) skips.push_back({spec.name + " on " + d.name, "the image contains NaN or Inf"});
    // Shear-warp draws on the CPU, whatever context the bench holds.
    const bool cpu = spec.mode == RenderMode::shear_warp;
    p.backend = cpu ? "cpu" : std::string(to_string(context.backend()));
    p.gl_renderer = cpu ? "none (CPU)" : context.gl_renderer();
    std::printf("%-22s %-9s %-10s spv %-5g d %-8.4g %5lld slices  %9.2f ms  RMSE %.5f  PSNR %6.2f  max %.4f%s\n",
                p.mode.c_str(), p.dataset.c_str(), view_label(view).c_str(), spv, p.sample_distance,
                static_cast<long long>(p.slices), p.ms.median, p.error->rmse, p.error->psnr, p.error->max_abs,
                p.cpu_ms > 0 ? ("  CPU " + number_text(p.cpu_ms) + " ms").c_str() : "");
    std::fflush(stdout);
    points.push_back(p);
    // Up to 1 sample per voxel every setting is measured, slow or not: the
    // summary sets splat against slice2d at 0.5 and 1.
    if (over_budget && spv >= 1 && spv != params.densities.back()) {
      char what[160], why[160];
      std::snprintf(what, sizeof what, "%s on %s above %g per voxel", spec.name.c_str(), d.name.c_str(), spv);
      std::snprintf(why, sizeof why, "the warm-up frame at %g samples per voxel took %.0f ms, over the %.0f ms budget",
                    spv, warm_up, params.frame_budget_ms);
      skips.push_back({what, why});
      std::cerr << "lamina bench: skipping denser " << spec.name << " on " << d.name << ": " << why << "\n";
      break;
    }
  }
  return true;
}

// slice3d's sample efficiency on one dataset and view (EfficiencyPoint):
// params.frames pairs of frames, default and skipping off alternately, then
// one counted frame per side.
EfficiencyPoint measure_efficiency(const BenchParams& params, const BenchDataset& d, VolumeRenderer& renderer,
                                   Context& context, const Camera& camera, const BenchView& view) {
  RenderParams with;
  with.sample_distance = std::min({d.volume.spacing.x, d.volume.spacing.y, d.volume.spacing.z}) / 2;
  RenderParams without = with;
  without.skip_empty_space = false;
  without.early_termination = false;
  FrameStats stats;
  timed_frame(context, renderer, camera, without, stats);  // warm-up: the variant's program
  std::vector<double> with_ms, without_ms;
  for (int f = 0; f < params.frames; ++f) {
    with_ms.push_back(timed_frame(context, renderer, camera, with, stats));
    without_ms.push_back(timed_frame(context, renderer, camera, without, stats));
  }
  EfficiencyPoint e;
  e.dataset = d.name;
  e.view = view;
  e.default_ms = summarize_times(with_ms).median;
  e.unskipped_ms = summarize_times(without_ms).median;
  with.count_samples = without.count_samples = true;
  e.default_samples = renderer.draw(camera, with).samples;
  e.unskipped_samples = renderer.draw(camera, without).samples;
  context.finish();
  std::printf("%-22s %-9s %-10s default %8.2f ms %6.2f M samples, skipping off %8.2f ms %6.2f M: efficiency %.0f%%\n",
              "slice3d efficiency", d.name.c_str(), view_label(view).c_str(), e.default_ms,
              double(e.default_samples) * 1e-6, e.unskipped_ms, double(e.unskipped_samples) * 1e-6,
              100 * e.efficiency());
  std::fflush(stdout);
  return e;
}

// VolPack on one dataset and view (as the VTK peers: a point of its own,
// measured against the same reference); its classification time apart.
void bench_volpack(const BenchParams& params, const BenchDataset& d, const Camera& camera, const BenchView& view,
                   const Image& reference, std::vector<BenchPoint>& points, std::vector<BenchSkip>& skips,
                   std::vector<std::string>& classify_lines) {
  if (auto why = volpack_unavailable(d.volume, camera)) {
    skips.push_back({"volpack on " + d.name, *why});
    return;
  }
  VolpackFrame frame;
  try {
    render_volpack(d.volume, d.tf, camera, 1);  // warm-up
    frame = render_volpack(d.volume, d.tf, camera, params.frames);
  } catch (const Error& e) {
    skips.push_back({"volpack on " + d.name, e.what()});
    return;
  }
  BenchPoint p;
  p.mode = "volpack";
  p.dataset = d.name;
  p.view = view;
  p.width = camera.width;
  p.height = camera.height;
  p.samples_per_voxel = 1;
  p.sample_distance = frame.sample_distance;
  p.frames = params.frames;
  p.ms = frame.frame_ms;
  p.cpu_ms = frame.frame_cpu_ms;
  p.error = compare_images(frame.image, reference);
  p.displayed = displayed_error(frame.image, reference, params.background);
  p.backend = "cpu";
  p.gl_renderer = "VolPack";
  std::printf("%-22s %-9s %-10s one sample per slice  classify %8.2f ms  frame %9.2f ms  RMSE %.5f  CPU %.2f ms\n",
              "volpack", d.name.c_str(), view_label(view).c_str(), frame.classify_ms, p.ms.median, p.error->rmse,
              p.cpu_ms);
  std::fflush(stdout);
  char line[160];
  std::snprintf(line, sizeof line, "%s %s: %.1f ms (frame %.1f ms)", d.name.c_str(), view_label(view).c_str(),
                frame.classify_ms, p.ms.median);
  classify_lines.push_back(line);
  points.push_back(p);
}

// Shear-warp's answer to a new transfer function: the function changed
// (opacity moved by 1% of the data range, so bricks re-classify) and one
// frame, alternated with a frame alone, at the default sample distance.
std::string measure_tf_change(const BenchParams& params, const BenchDataset& d, VolumeRenderer& renderer,
                              const Camera& camera, const BenchView& view) {
  TransferFunction moved = d.tf;
  const double step = 0.01 * data_range(d.volume).width();
  for (OpacityPoint& o : moved.opacities) o.x += step;
  const RenderParams rp;
  renderer.draw(camera, rp);
  std::vector<double> changed_ms, frame_ms;
  for (int f = 0; f < params.frames; ++f) {
    const auto start = Clock::now();
    renderer.set_transfer_function(f % 2 ? d.tf : moved);
    renderer.draw(camera, rp);
    changed_ms.push_back(milliseconds_since(start));
    const auto frame_start = Clock::now();
    renderer.draw(camera, rp);
    frame_ms.push_back(milliseconds_since(frame_start));
  }
  renderer.set_transfer_function(d.tf);
  const double changed = summarize_times(changed_ms).median, frame = summarize_times(frame_ms).median;
  char line[200];
  std::snprintf(line, sizeof line, "%s %s: new transfer function + one frame %.1f ms, a frame %.1f ms: %.2f frames (target <= 2) %s",
                d.name.c_str(), view_label(view).c_str(), changed, frame, changed / frame,
                changed <= 2 * frame ? "PASS" : "FAIL");
  std::printf("shear-warp tf change    %s\n", line);
  return line;
}

}  // namespace

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

ModeSpec parse_mode_spec(const std::string& text) {
  ModeSpec spec{text};
  const size_t plus = text.find('+');
  spec.mode = parse_render_mode(text.substr(0, plus), "modes");
  if (spec.mode == RenderMode::reference) throw_usage("modes", "the reference is the yardstick, not a mode to bench");
  if (plus != std::string::npos) {
    if (text.substr(plus + 1) != "preintegrated") throw_usage("modes", "unknown option in '" + text + "'");
    spec.preintegrated = true;
  }
  return spec;
}

std::string view_label(const BenchView& view) {
  char text[64];
  std::snprintf(text, sizeof text, "az%g_el%g", view.azimuth, view.elevation);
  return text;
}

std::vector<BenchPoint> merge_rounds(const std::vector<BenchPoint>& points) {
  std::vector<BenchPoint> merged;
  std::vector<std::vector<double>> medians, cpu_medians;
  for (const BenchPoint& p : points) {
    auto same = [&](const BenchPoint& q) {
      return q.mode == p.mode && q.dataset == p.dataset && q.view.azimuth == p.view.azimuth &&
             q.view.elevation == p.view.elevation && q.samples_per_voxel == p.samples_per_voxel;
    };
    const auto it = std::find_if(merged.begin(), merged.end(), same);
    if (it == merged.end()) {
      merged.push_back(p);
      medians.push_back({p.ms.median});
      cpu_medians.push_back({p.cpu_ms});
      continue;
    }
    it->ms.min = std::min(it->ms.min, p.ms.min);
    it->ms.max = std::max(it->ms.max, p.ms.max);
    it->frames += p.frames;
    medians[size_t(it - merged.begin())].push_back(p.ms.median);
    cpu_medians[size_t(it - merged.begin())].push_back(p.cpu_ms);
  }
  for (size_t i = 0; i < merged.size(); ++i) {
    merged[i].ms.median = summarize_times(medians[i]).median;
    merged[i].cpu_ms = median(cpu_medians[i]);
  }
  return merged;
}

ErrorMetrics displayed_error(const Image& image, const Image& reference, const glm::dvec3& background) {
  Image shown = with_background(image, glm::vec3(background));
  for (glm::vec4& p : shown.pixels)
    for (int k = 0; k < 3; ++k) p[k] = std::round(std::clamp(p[k], 0.0f, 1.0f) * 255.0f) / 255.0f;
  return compare_images(shown, with_background(reference, glm::vec3(background)), {.include_alpha = false});
}

void run_bench(const BenchParams& b) {
  const std::optional<Backend> backend = parse_backend(b.backend, "backend");
  std::vector<ModeSpec> mode_specs;
  for (const std::string& m : b.modes) mode_specs.push_back(parse_mode_spec(m));

  fs::create_directories(b.out);
  const auto start = Clock::now();
  std::vector<PrecisionRow> precision;
  if (b.precision) {
    precision = run_precision_study(b.backend);
    write_precision_csv((fs::path(b.out) / "precision.csv").string(), precision);
    std::cout << precision_markdown(precision);
  }
  BenchSummary summary;
  summary.params = &b;
  std::vector<BenchPoint> points;
  std::vector<BenchSkip> skips;
  std::vector<EfficiencyPoint> efficiency;
  std::vector<std::string> plots;
  const std::string csv = (fs::path(b.out) / "bench.csv").string();
  if (b.sweep) {
    auto context = create_offscreen_context(backend);
    summary.gl_renderer = context->gl_renderer();
    summary.backend = std::string(to_string(context->backend()));
    std::optional<std::string> no_peer_reason = !b.peers       ? std::string("the peers are off (--no-peers)")
                                                 : !b.vtk_peers ? std::string("the VTK peers are off (--no-vtk-peers)")
                                                                : peers_unavailable(b);
    std::optional<PeerDisplay> display;
    if (!no_peer_reason) {
      try {
        display.emplace();
      } catch (const Error& e) {
        no_peer_reason = e.what();
      }
    }
    if (no_peer_reason) {
      summary.peers_note = *no_peer_reason;
      if (b.peers) std::cerr << "lamina bench: the VTK peers do not run: " << *no_peer_reason << "\n";
    }

    for (const std::string& spec : b.datasets) {
      std::optional<BenchDataset> d = load_dataset(b, spec);
      if (!d) {
        skips.push_back({"dataset " + spec, "not found in " + b.data_dir});
        continue;
      }
      std::cout << "dataset " << d->name << ": " << d->volume.dims.x << "x" << d->volume.dims.y << "x"
                << d->volume.dims.z << " " << to_string(d->volume.type) << ", transfer function '" << d->tf.name
                << "'\n";
      std::vector<std::unique_ptr<VolumeRenderer>> renderers(mode_specs.size());
      for (size_t m = 0; m < mode_specs.size(); ++m) {
        try {
          renderers[m] = make_renderer(mode_specs[m].mode, *context);
          renderers[m]->set_volume(d->volume);
          renderers[m]->set_transfer_function(d->tf);
        } catch (const Error& e) {
          renderers[m].reset();
          skips.push_back({mode_specs[m].name + " on " + d->name, e.what()});
          std::cerr << "lamina bench: skipping " << mode_specs[m].name << " on " << d->name << ": " << e.what()
                    << "\n";
        }
      }
      for (const BenchView& view : b.views) {
        const Camera camera = make_volume_camera(
            d->volume, {.azimuth = view.azimuth, .elevation = view.elevation, .width = b.width, .height = b.height});
        const Image reference = reference_image(b, *d, camera, view, summary.reference_times);
        std::vector<bool> measured(mode_specs.size(), true);
        for (int round = 0; round < b.rounds; ++round) {
          if (b.rounds > 1) std::cout << "round " << round + 1 << " of " << b.rounds << "\n";
          std::vector<BenchSkip> round_skips;
          for (size_t m = 0; m < mode_specs.size(); ++m) {
            if (!renderers[m] || !measured[m]) continue;
            measured[m] = bench_mode(b, *d, mode_specs[m], *renderers[m], *context, camera, view, reference, points,
                                     round_skips);
            if (!measured[m] || mode_specs[m].mode != RenderMode::slice3d || mode_specs[m].preintegrated) continue;
            try {
              efficiency.push_back(measure_efficiency(b, *d, *renderers[m], *context, camera, view));
            } catch (const Error& e) {
              round_skips.push_back({"slice3d sample efficiency on " + d->name, e.what()});
            }
          }
          if (display) run_peers(b, *d, view, reference, *display, points, round_skips);
          if (b.peers) bench_volpack(b, *d, camera, view, reference, points, round_skips, summary.volpack_classify);
          for (size_t m = 0; m < mode_specs.size(); ++m)
            if (round == 0 && renderers[m] && measured[m] && mode_specs[m].mode == RenderMode::shear_warp)
              summary.shear_warp_tf_change.push_back(measure_tf_change(b, *d, *renderers[m], camera, view));
          for (const BenchSkip& s : round_skips)
            if (std::none_of(skips.begin(), skips.end(), [&](const BenchSkip& k) { return k.what == s.what; }))
              skips.push_back(s);
        }
        for (size_t m = 0; m < mode_specs.size(); ++m)
          if (!measured[m]) renderers[m].reset();
      }
      points = merge_rounds(points);
      write_bench_csv(csv, points);
    }
    points = merge_rounds(points);
    write_bench_csv(csv, points);
    plots = plot_bench(b.out, points);
    summary.efficiency = merge_efficiency_rounds(efficiency);
    if (!summary.efficiency.empty()) std::cout << efficiency_markdown(summary.efficiency);
  }
  const std::vector<TargetCheck> checks = check_target(points);
  if (!checks.empty()) std::cout << target_report(checks);
  summary.wall_seconds = milliseconds_since(start) / 1000;
  const std::string summary_path = (fs::path(b.out) / "summary.md").string();
  write_summary(summary_path, summary, points, skips, checks, precision, plots);
  if (b.sweep) std::cout << csv << "\n";
  std::cout << summary_path << "\n";
}

}  // namespace lamina::bench
