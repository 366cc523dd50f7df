// The benchmark harness behind `lamina bench`: run time against error for
// every mode, the VTK peers beside them, and the framebuffer precision study.
// The pieces: sweep.cpp (run_bench, merge_rounds), peers.cpp (VTK),
// report.cpp (CSV, plots, target check, summary) and precision.cpp. The
// command (src/cli/bench_command.cpp) only turns flags into BenchParams.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/common/timing.h"
#include "lamina/image/image.h"
#include "lamina/render/renderer.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/volume.h"

namespace lamina::bench {

struct BenchView {
  double azimuth = 0;
  double elevation = 0;
};
// "az30_el20": the view's name in files and the CSV.
std::string view_label(const BenchView& view);

// The process's CPU time (every thread) in milliseconds.
double process_cpu_ms();

struct BenchParams {
  std::string out = "bench-results";
  std::string data_dir = "data";
  std::string peer_script = "benchmarks/peers/vtk_peer.py";
  std::vector<std::string> datasets;       // names (engine, head, ...), phantom[:NAME] or file paths
  std::vector<std::string> modes;          // slice3d, slice3d+preintegrated, slice2d, splat
  std::vector<double> densities;           // slices (samples) per voxel: d = smallest spacing / spv
  std::vector<double> peer_densities;      // the same for VTK's ray casters
  std::vector<BenchView> views;
  int width = 512;
  int height = 512;
  int frames = 5;                          // timed frames after one warm-up frame
  // Sweeps of each view, one after the other (modes and peers alike), so
  // that a burst of load on a shared machine hits one round, not one mode.
  int rounds = 1;
  // A warm-up frame slower than this (0: no limit) gets only the frames that
  // fit in 5x the budget, and the mode's denser settings beyond 1 per voxel are skipped.
  double frame_budget_ms = 0;
  std::string tf;                          // --tf for every dataset; empty: each dataset's own default
  std::string backend = "auto";
  glm::dvec3 background{0.0};              // for the displayed-image error and the peers
  bool peers = true;
  bool vtk_peers = true;                    // false: VolPack alone of the peers
  bool precision = true;
  bool sweep = true;                       // false: the precision study alone
  std::string command_line;                // as given, for the summary
};

// Runs the sweep (unless only the precision study is asked for), writes
// OUT/bench.csv, the plots, precision.csv and summary.md, and prints progress.
void run_bench(const BenchParams& params);

// A --modes entry: "slice3d+preintegrated" is slice3d with pre-integration.
// Throws a usage error for an unknown mode or option, or the reference.
struct ModeSpec {
  std::string name;
  RenderMode mode = RenderMode::slice3d;
  bool preintegrated = false;
};
ModeSpec parse_mode_spec(const std::string& text);

// One measured point of the sweep (lamina or a peer).
struct BenchPoint {
  std::string mode;            // slice3d, slice3d+preintegrated, ..., vtk-gpu, vtk-fixedpoint
  std::string dataset;
  BenchView view;
  int width = 0;
  int height = 0;
  double samples_per_voxel = 0;
  double sample_distance = 0;
  int64_t slices = 0;          // 0 for ray casters
  int frames = 0;
  TimeSummary ms;
  // The process's CPU time per frame, all its threads (shear-warp and
  // VolPack, which draw on the CPU; 0 for the others): on a machine other
  // jobs load, the work a frame costs whatever the scheduler gives it.
  double cpu_ms = 0;
  // Against the reference, premultiplied RGBA before the background (SPEC 5);
  // absent for the peers, whose PNG holds no alpha.
  std::optional<ErrorMetrics> error;
  // The picture as shown: RGB over the background, 8 bits per channel (a
  // PNG), against the reference over the same background. Every point has it,
  // so lamina and the peers are compared on equal terms.
  ErrorMetrics displayed;
  std::string backend;
  std::string gl_renderer;

  bool is_peer() const { return mode.rfind("vtk-", 0) == 0 || mode == "volpack"; }
};

// The rounds' points of one setting (mode, dataset, view, samples per voxel)
// as one: the median of the rounds' median frame times, the smallest
// minimum and largest maximum, all their frames; the rest from the first
// (the images, hence the errors, are the same every round).
std::vector<BenchPoint> merge_rounds(const std::vector<BenchPoint>& points);

// Sample efficiency: slice3d's default frame (empty-space
// skipping and early termination) against the same shader with both off, at
// the default sample distance (2 samples per voxel), the two frames
// alternated; the samples are counted in one more, untimed, frame per side
// (counting costs time). The rate is samples per millisecond; the target is
// a default frame at >= 75% of the rate without skipping.
struct EfficiencyPoint {
  std::string dataset;
  BenchView view;
  double default_ms = 0;          // median frame time with skipping and termination
  double unskipped_ms = 0;        // the same without either
  int64_t default_samples = 0;
  int64_t unskipped_samples = 0;
  double efficiency() const {
    return default_ms > 0 && unskipped_ms > 0 && unskipped_samples > 0
               ? (double(default_samples) / default_ms) / (double(unskipped_samples) / unskipped_ms)
               : 0;
  }
  bool passed() const { return efficiency() >= 0.75; }
};
// One point per dataset and view: the median of the rounds' median times.
std::vector<EfficiencyPoint> merge_efficiency_rounds(const std::vector<EfficiencyPoint>& points);
// The summary's table, one row per point with its PASS/FAIL.
std::string efficiency_markdown(const std::vector<EfficiencyPoint>& points);

// A mode or a setting that could not be measured, and why.
struct BenchSkip {
  std::string what;
  std::string reason;
};

// A dataset as the sweep renders it.
struct BenchDataset {
  std::string name;
  Volume volume;
  TransferFunction tf;
};

// The peers' side: VTK's GPU and fixed-point ray casters through vtk_peer.py.
// Returns why the peers cannot run here, or nothing when they can.
std::optional<std::string> peers_unavailable(const BenchParams& params);
// Starts an X server for VTK when none is reachable; stops it when destroyed.
class PeerDisplay {
 public:
  PeerDisplay();
  ~PeerDisplay();
  PeerDisplay(const PeerDisplay&) = delete;
  PeerDisplay& operator=(const PeerDisplay&) = delete;
  const std::string& display() const { return display_; }

 private:
  std::string display_;
  int server_pid_ = 0;
};
// Runs both VTK mappers at every peer density on one dataset and view, and
// measures their pictures against `reference` (premultiplied, before the background).
void run_peers(const BenchParams& params, const BenchDataset& dataset, const BenchView& view,
               const Image& reference, const PeerDisplay& display, std::vector<BenchPoint>& points,
               std::vector<BenchSkip>& skips);

// VolPack (volpack_peer.cpp): the same volume, transfer function, camera and
// image size through its C API, pre-classified, on one core.
struct VolpackFrame {
  Image image;              // premultiplied RGBA, 8 bits per channel as VolPack writes it
  TimeSummary frame_ms;     // vpRenderClassifiedVolume
  double frame_cpu_ms = 0;  // the process's CPU time per frame (median)
  double classify_ms = 0;   // vpClassifyVolume: the run-length encoding of the classified voxels
  double sample_distance = 0;  // the stretch of ray one VolPack sample stands for
};
// Why VolPack cannot draw this volume or view (perspective, f32 or beyond 16
// bits), or nothing.
std::optional<std::string> volpack_unavailable(const Volume& volume, const Camera& camera);
VolpackFrame render_volpack(const Volume& volume, const TransferFunction& tf, const Camera& world_camera, int frames);

// The displayed-image error of `image` against `reference`, both premultiplied
// before the background: RGB over the background, `image` quantised to 8 bits.
ErrorMetrics displayed_error(const Image& image, const Image& reference, const glm::dvec3& background);

// The product's target against the peers, for one dataset and view.
struct TargetCheck {
  std::string dataset;
  BenchView view;
  int peer_points = 0;
  int peer_points_beaten = 0;        // a lamina point with no more error in at most half the time
  std::vector<std::string> unbeaten; // the peer points without one, described
  double best_peer_rmse = 0;         // VTK's best accuracy (displayed RMSE)
  double best_peer_ms = 0;
  double lamina_ms_at_best = 0;      // the fastest lamina point at least as accurate; 0: none
  bool all_beaten() const { return peer_points_beaten == peer_points; }
  double speedup_at_best() const { return lamina_ms_at_best > 0 ? best_peer_ms / lamina_ms_at_best : 0; }
  bool passed() const { return all_beaten() && speedup_at_best() >= 3; }
};
std::vector<TargetCheck> check_target(const std::vector<BenchPoint>& points);

void write_bench_csv(const std::string& path, const std::vector<BenchPoint>& points);
// One PNG per dataset and view: error (log) against frame time (log), one
// curve per mode. Returns the files written; a missing gnuplot is a warning.
std::vector<std::string> plot_bench(const std::string& dir, const std::vector<BenchPoint>& points);

// The framebuffer precision study: RGBA8, RGBA16F, RGBA32F at 256, 1024 and
// 4096 slices through a slab of known transmittance.
struct PrecisionRow {
  std::string format;
  int64_t requested_slices = 0; // --slices N: N planes' spacing across the slab
  int64_t slices = 0;           // planes drawn (those strictly inside the box)
  double exact_alpha = 0;       // 1 - (1 - a)^(L / d0)
  double rendered_alpha = 0;    // at the image centre
  ErrorMetrics error;           // RGBA against the exact image
};
std::vector<PrecisionRow> run_precision_study(const std::string& backend);
std::string precision_markdown(const std::vector<PrecisionRow>& rows);
void write_precision_csv(const std::string& path, const std::vector<PrecisionRow>& rows);

// DIR/summary.md: the command, the machine, the points, what was skipped,
// the target check and the precision table.
struct BenchSummary {
  const BenchParams* params = nullptr;
  std::string gl_renderer;
  std::string backend;
  std::vector<std::string> reference_times;   // "engine az30_el20: 17.6 s"
  std::string peers_note;                      // why the peers did not run, or empty
  std::vector<EfficiencyPoint> efficiency;     // slice3d's sample efficiency per dataset and view
  // VolPack's classification (vpClassifyVolume) per dataset and view, apart from its frames.
  std::vector<std::string> volpack_classify;
  // Shear-warp's new transfer function and one frame, against a frame alone.
  std::vector<std::string> shear_warp_tf_change;
  double wall_seconds = 0;
};

// Shear-warp against VolPack on one dataset and view: the fastest shear-warp
// point with no more displayed error than VolPack's image.
struct VolpackCheck {
  std::string dataset;
  BenchView view;
  double volpack_rmse = 0, volpack_ms = 0;
  double volpack_cpu_ms = 0;
  double shear_warp_ms = 0;      // 0: no shear-warp point is as accurate
  double shear_warp_rmse = 0;
  double shear_warp_spv = 0;
  double shear_warp_cpu_ms = 0;  // all its threads
  double speedup() const { return shear_warp_ms > 0 ? volpack_ms / shear_warp_ms : 0; }
  double cpu_speedup() const { return shear_warp_cpu_ms > 0 ? volpack_cpu_ms / shear_warp_cpu_ms : 0; }
  bool passed() const { return speedup() >= 2; }
};
std::vector<VolpackCheck> check_volpack(const std::vector<BenchPoint>& points);

// Shear-warp against slice3d at one VTK point: the fastest point of each
// with no more displayed error than the VTK point's image.
struct SliceCheck {
  std::string dataset;
  BenchView view;
  std::string peer;              // "vtk-gpu spv 2"
  double peer_rmse = 0;
  double slice3d_ms = 0, slice3d_rmse = 0;      // 0 ms: no slice3d point is as accurate
  double shear_warp_ms = 0, shear_warp_rmse = 0;  // 0 ms: no shear-warp point is as accurate
  // Shear-warp no slower than slice3d (or slice3d has no point this accurate and shear-warp has).
  bool no_slower() const {
    return shear_warp_ms > 0 && (slice3d_ms == 0 || shear_warp_ms <= slice3d_ms);
  }
};
std::vector<SliceCheck> check_shear_warp_against_slice3d(const std::vector<BenchPoint>& points);
std::string slice_check_markdown(const std::vector<SliceCheck>& checks);
std::string volpack_markdown(const std::vector<VolpackCheck>& checks);
std::string target_report(const std::vector<TargetCheck>& checks);

void write_summary(const std::string& path, const BenchSummary& summary, const std::vector<BenchPoint>& points,
                   const std::vector<BenchSkip>& skips, const std::vector<TargetCheck>& checks,
                   const std::vector<PrecisionRow>& precision, const std::vector<std::string>& plots);

// Single-quoted for /bin/sh.
std::string shell_quote(const std::string& text);

// `lamina bench --large` (large.cpp): synthetic volumes beyond one texture
// or the texture budget, generated into temporary NRRD files (streamed to
// disk a slice at a time, never built in memory, removed afterwards) and read
// as a user's file is: mapped, or for gzip decoded once into the cache. Each
// case runs in its own process so that its peak RSS is its own.
struct LargeCase {
  std::string name;
  glm::ivec3 dims{0};
  VoxelType type = VoxelType::u8;
  int gpu_memory_mb = 0;  // 0: the default budget
  int memory_mb = 0;      // host memory budget (--memory); 0: none
  bool gzip = false;      // a gzip NRRD (read through the cache), else raw encoding (mapped)
  // An OME-Zarr that `lamina convert` writes from the raw NRRD (blosc-zstd,
  // 64^3 chunks, a pyramid), read as `lamina render` reads it: whole, or
  // from its chunks where the volume pages (beyond the texture budget or --memory).
  bool zarr = false;
};
const std::vector<LargeCase>& large_cases();
// The case named `name`; a usage error naming --cases otherwise.
const LargeCase& find_large_case(const std::string& name);
// A spherical shell and an off-centre blob in [0, 1] (u8: 0..255).
Volume synthetic_volume(const LargeCase& c);

// A temporary file, removed when this goes (also when a case fails).
struct TemporaryPath {
  std::string path;
  explicit TemporaryPath(std::string p) : path(std::move(p)) {}
  TemporaryPath(const TemporaryPath&) = delete;
  TemporaryPath& operator=(const TemporaryPath&) = delete;
  ~TemporaryPath();
};
// The case's volume written as a NRRD file (raw or gzip) under the temporary
// folder ($TMPDIR or /tmp), one z-slice at a time; for a zarr case, converted
// to OME-Zarr (the NRRD removed once converted).
std::unique_ptr<TemporaryPath> write_synthetic_file(const LargeCase& c);

struct LargeRunParams {
  bool shading = false;
  int frames = 3;          // timed frames after the first
  int gpu_memory_mb = 0;   // 0: the case's own budget
  int memory_mb = 0;       // 0: the case's own budget
  std::string file;        // the case's file (write_synthetic_file); "": written here and removed
};
// One case in this process, 512x512 at 1 sample per voxel: the time to open
// the file (first and second open: for gzip, decoding into a fresh cache,
// then mapping it), time to the first image after it, median frame, peak RSS
// (getrusage), texture and page figures, as one JSON object.
std::string run_large_case(const LargeCase& c, const LargeRunParams& params);
// The table of docs/large-volumes.md: its header, and the row of one run's JSON (empty: the
// run failed with `exit_code`).
std::string large_table_header();
// The rows of the 4-rank table for the chunked file `path` of case `name`:
// `lamina-mpi render` (next to the executable `self`) on 4 ranks through
// mpirun, each rank's bytes and chunks read; one row saying why where it cannot run.
std::string large_ranks_rows(const std::string& name, const std::string& path, const std::string& self);
// Writes docs/bench/large-volumes.md: the command that made it (`args`), the
// machine, the cases' table and the 4-rank rows.
void write_large_markdown(const std::string& path, const std::vector<std::string>& args, const std::string& table,
                          const std::string& ranks_rows);
std::string large_table_row(const std::string& name, bool shading, const std::string& json, int exit_code);

}  // namespace lamina::bench
