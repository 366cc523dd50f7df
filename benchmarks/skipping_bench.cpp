// slice3d with and without what it can skip, at
// 512 x 512 and 2 slices per voxel:
//   - the aneurism (256^3, sparse vessels): empty-space skipping on vs off;
//   - the engine with an opaque metal transfer function: early termination on vs off;
//   - the engine shaded vs unshaded;
//   - sample efficiency: the default frame (skipping and
//     termination) against skipping off on the engine, the head and the
//     aneurism with their default transfer functions, in the view of
//     `lamina bench` (azimuth 30, elevation 20); "efficiency" is the default
//     frame's samples per millisecond over those of the frame without skipping;
//   - 8- and 16-bit data held in their own precision (R8, R16) against as
//     floats (TexelFormat), the default frame of the engine, the aneurism
//     and the head, and 8-bit data against widened to R16, at 0.5, 0.75, 1
//     and 2 samples per voxel (the benchmark's argument, in hundredths);
//   - the default frame with and without trimming the empty bricks at the
//     ends of a fragment's run (Slice3dOptions::trim_empty_bricks), at 0.75
//     and 2 samples per voxel, and trimming in bricks only against in finer
//     cells (trim_cell_size), at 0.5, 0.75, 1 and 2;
//   - the texture in the volume's axis order against laid out along the
//     view (view_aligned_texture), at 0.5, 0.75 and 2.
// Each benchmark draws the two sides' frames alternately, so the machine's
// noise hits both alike, and reports each side's median frame time and the
// median of the per-pair ratios; the work counters come from one more
// frame per side with the samples counted (untimed: counting costs time).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "lamina/common/timing.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/readers.h"
#include "support/transfer_functions.h"

namespace lamina {
namespace {

Context& context() {
  static std::unique_ptr<Context> c = create_offscreen_context();
  c->make_current();
  return *c;
}

// A volume of the repository's data/ folder, read once.
const Volume& dataset(const std::string& name) {
  static std::map<std::string, Volume> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    it = cache.emplace(name, read_volume((std::filesystem::path(LAMINA_DATA_DIR) / name).string())).first;
  }
  return it->second;
}

// Process CPU time (llvmpipe's threads included): steadier than wall time
// on a loaded machine, so the counters report both.
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}
double last_cpu_ms = 0;  // of the last timed frame
double timed_frame(Slice3dRenderer& renderer, const Camera& camera, const RenderParams& params) {
  context().finish();
  const double cpu = cpu_ms();
  const auto start = std::chrono::steady_clock::now();
  renderer.draw(camera, params);
  context().finish();
  last_cpu_ms = cpu_ms() - cpu;
  return milliseconds_since(start);
}

struct Side {
  Slice3dRenderer& renderer;
  RenderParams params;
};

// Frames without (`base`) and with (`with`) a feature, alternately. A
// speed-up reports base / with; a cost (shading) with / base.
void compare_sides(benchmark::State& state, const Volume& volume, const TransferFunction& tf, const Side& base_side,
                   const Side& with_side, bool cost, double azimuth, double elevation) {
  const RenderParams &base = base_side.params, &with = with_side.params;
  for (Slice3dRenderer* r : {&base_side.renderer, &with_side.renderer}) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
  const Camera camera = make_volume_camera(
      volume, {.azimuth = azimuth, .elevation = elevation, .perspective = false, .width = 512, .height = 512});
  timed_frame(base_side.renderer, camera, base);  // warm: programs, tables and buffers built once
  timed_frame(with_side.renderer, camera, with);
  std::vector<double> base_ms, with_ms, ratio, base_cpu, with_cpu;
  for (auto _ : state) {
    const double a = timed_frame(base_side.renderer, camera, base);
    base_cpu.push_back(last_cpu_ms);
    const double b = timed_frame(with_side.renderer, camera, with);
    with_cpu.push_back(last_cpu_ms);
    base_ms.push_back(a);
    with_ms.push_back(b);
    ratio.push_back(cost ? b / a : a / b);
    state.SetIterationTime((a + b) * 1e-3);
  }
  auto counted = [&](const Side& side) {
    RenderParams params = side.params;
    params.count_samples = true;
    return side.renderer.draw(camera, params);
  };
  const FrameStats a = counted(base_side), b = counted(with_side);
  state.SetLabel(volume.source + ", tf " + tf.name + ", " + context().gl_renderer());
  state.counters["base_ms"] = median(base_ms);
  state.counters["with_ms"] = median(with_ms);
  state.counters[cost ? "cost" : "speedup"] = median(ratio);
  state.counters["base_samples"] = double(a.samples);
  state.counters["with_samples"] = double(b.samples);
  state.counters["with_skipped"] = double(b.samples_skipped);
  state.counters["bricks_drawn"] = double(b.bricks_drawn);
  state.counters["bricks_total"] = double(b.bricks_total);
  state.counters["slab_polygons"] = double(b.slab_polygons);
  state.counters["fragments"] = double(b.fragments_shaded);
  state.counters["base_fragments"] = double(a.fragments_shaded);
  state.counters["base_cpu"] = median(base_cpu);
  state.counters["with_cpu"] = median(with_cpu);
  if (!cost && a.samples > 0 && b.samples > 0)
    state.counters["cpu_efficiency"] = (double(b.samples) / median(with_cpu)) / (double(a.samples) / median(base_cpu));
  if (!cost && a.samples > 0 && median(with_ms) > 0)
    state.counters["efficiency"] = (double(b.samples) / median(with_ms)) / (double(a.samples) / median(base_ms));
}

// The same with one renderer.
void compare(benchmark::State& state, const Volume& volume, const TransferFunction& tf, const RenderParams& base,
             const RenderParams& with, bool cost = false, double azimuth = -35, double elevation = 25) {
  Slice3dRenderer renderer(context());
  compare_sides(state, volume, tf, {renderer, base}, {renderer, with}, cost, azimuth, elevation);
}

RenderParams skipping(bool skip, bool terminate, bool shading = false) {
  RenderParams params;
  params.skip_empty_space = skip;
  params.early_termination = terminate;
  params.shading = shading;
  return params;
}

const Volume& aneurism() { return dataset("ct_aneurism_256x256x256_u8.vti"); }
const Volume& engine() { return dataset("ct_engine_256x256x128_u8.vti"); }
const Volume& head() { return dataset("ct_head_vtk_headsq_64x64x93_i16.nrrd"); }

// The default frame against skipping off, with the dataset's default transfer function.
void efficiency(benchmark::State& s, const Volume& volume) {
  compare(s, volume, resolve_transfer_function("default", volume), skipping(false, false), skipping(true, true), false,
          30, 20);
}
void BM_EngineSampleEfficiency(benchmark::State& s) { efficiency(s, engine()); }
void BM_HeadSampleEfficiency(benchmark::State& s) { efficiency(s, head()); }
void BM_AneurismSampleEfficiency(benchmark::State& s) { efficiency(s, aneurism()); }

// The default frame at s.range(0) / 100 samples per voxel.
RenderParams at_rate(const Volume& volume, int64_t hundredths) {
  RenderParams params;
  params.sample_distance = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z}) * 100.0 / double(hundredths);
  return params;
}

// The default frame of a renderer with `base` against one with `with`, at
// s.range(0) / 100 samples per voxel.
void compare_options(benchmark::State& s, const Volume& volume, const Slice3dOptions& base,
                     const Slice3dOptions& with) {
  Slice3dRenderer a(context(), base), b(context(), with);
  const RenderParams params = at_rate(volume, s.range(0));
  compare_sides(s, volume, resolve_transfer_function("default", volume), {a, params}, {b, params}, false, 30, 20);
}

// The data in its own precision against as floats.
void texel_format(benchmark::State& s, const Volume& volume) {
  compare_options(s, volume, {.texel_format = TexelFormat::native}, {.texel_format = TexelFormat::float32});
}
void BM_EngineTexelFormat(benchmark::State& s) { texel_format(s, engine()); }
void BM_AneurismTexelFormat(benchmark::State& s) { texel_format(s, aneurism()); }
void BM_HeadTexelFormat(benchmark::State& s) { texel_format(s, head()); }

// 8-bit data in its own precision against widened to R16.
void texel_widened(benchmark::State& s, const Volume& volume) {
  compare_options(s, volume, {.texel_format = TexelFormat::native}, {.texel_format = TexelFormat::r16});
}
void BM_EngineTexelWidened(benchmark::State& s) { texel_widened(s, engine()); }
void BM_AneurismTexelWidened(benchmark::State& s) { texel_widened(s, aneurism()); }

// The texture in the volume's axis order against laid out along the view
// (Slice3dOptions::view_aligned_texture).
void texel_axes(benchmark::State& s, const Volume& volume) {
  compare_options(s, volume, {.view_aligned_texture = false}, {});
}
void BM_EngineViewAlignedTexture(benchmark::State& s) { texel_axes(s, engine()); }
void BM_AneurismViewAlignedTexture(benchmark::State& s) { texel_axes(s, aneurism()); }
void BM_HeadViewAlignedTexture(benchmark::State& s) { texel_axes(s, head()); }

// Trimming in bricks only against in 4-voxel cells too (Slice3dOptions::trim_cell_size).
void trim_cells(benchmark::State& s, const Volume& volume) { compare_options(s, volume, {.trim_cell_size = 0}, {}); }
void BM_EngineTrimEmptyCells(benchmark::State& s) { trim_cells(s, engine()); }
void BM_AneurismTrimEmptyCells(benchmark::State& s) { trim_cells(s, aneurism()); }
void BM_HeadTrimEmptyCells(benchmark::State& s) { trim_cells(s, head()); }

// Without and with trimming.
void trimming(benchmark::State& s, const Volume& volume) {
  compare_options(s, volume, {.trim_empty_bricks = false}, {});
}
void BM_EngineTrimEmptyBricks(benchmark::State& s) { trimming(s, engine()); }
void BM_AneurismTrimEmptyBricks(benchmark::State& s) { trimming(s, aneurism()); }
void BM_HeadTrimEmptyBricks(benchmark::State& s) { trimming(s, head()); }

void BM_AneurismSkipping(benchmark::State& s) {
  compare(s, aneurism(), test::vessel_tf(), skipping(false, false), skipping(true, false));
}
void BM_AneurismSkippingAndTermination(benchmark::State& s) {
  compare(s, aneurism(), test::vessel_tf(), skipping(false, false), skipping(true, true));
}
void BM_EngineMetalTermination(benchmark::State& s) {
  compare(s, engine(), test::metal_tf(), skipping(true, false), skipping(true, true));
}
void BM_EngineMetalTerminationWithoutSkipping(benchmark::State& s) {
  compare(s, engine(), test::metal_tf(), skipping(false, false), skipping(false, true));
}
void BM_EngineShadingCost(benchmark::State& s) {
  compare(s, engine(), test::metal_tf(), skipping(true, true), skipping(true, true, true), true);
}
void BM_EngineShadingCostWithoutSkipping(benchmark::State& s) {
  compare(s, engine(), test::metal_tf(), skipping(false, false), skipping(false, false, true), true);
}

#define LAMINA_PAIR_BENCHMARK(f) BENCHMARK(f)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(9)
LAMINA_PAIR_BENCHMARK(BM_AneurismSkipping);
LAMINA_PAIR_BENCHMARK(BM_AneurismSkippingAndTermination);
LAMINA_PAIR_BENCHMARK(BM_EngineMetalTermination);
LAMINA_PAIR_BENCHMARK(BM_EngineMetalTerminationWithoutSkipping);
LAMINA_PAIR_BENCHMARK(BM_EngineShadingCost);
LAMINA_PAIR_BENCHMARK(BM_EngineShadingCostWithoutSkipping);
LAMINA_PAIR_BENCHMARK(BM_EngineSampleEfficiency);
LAMINA_PAIR_BENCHMARK(BM_HeadSampleEfficiency);
LAMINA_PAIR_BENCHMARK(BM_AneurismSampleEfficiency);
LAMINA_PAIR_BENCHMARK(BM_EngineTexelFormat)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_AneurismTexelFormat)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_HeadTexelFormat)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_EngineTexelWidened)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_AneurismTexelWidened)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_EngineTrimEmptyBricks)->Arg(75)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_AneurismTrimEmptyBricks)->Arg(75)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_HeadTrimEmptyBricks)->Arg(75)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_EngineTrimEmptyCells)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_AneurismTrimEmptyCells)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_HeadTrimEmptyCells)->Arg(50)->Arg(75)->Arg(100)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_EngineViewAlignedTexture)->Arg(50)->Arg(75)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_AneurismViewAlignedTexture)->Arg(50)->Arg(75)->Arg(200);
LAMINA_PAIR_BENCHMARK(BM_HeadViewAlignedTexture)->Arg(50)->Arg(75)->Arg(200);

}  // namespace
}  // namespace lamina

BENCHMARK_MAIN();
