// slice3d frame time and the cost of slicing itself.
//
// The slicing overhead is everything a frame does besides taking samples:
// computing slab polygons, uploading them, rasterising them, draw and state
// changes. It is measured against the same renderer, shader and volume
// drawing (nearly) only full-screen quads: the same view zoomed in so that
// slabs cover the viewport. Samples are the renderer's own count
// (RenderParams::count_samples, from one untimed frame per view), so
//   overhead = 1 - (samples/s of the oblique frame) / (samples/s of quads).
// Both are timed alternately in one benchmark, so machine noise hits both.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <vector>

#include "lamina/common/timing.h"
#include "lamina/gl/context.h"
#include "lamina/render/renderer.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

Context& bench_context() {
  // Kept for the process: Mesa's exit handlers run before static destructors.
  static Context* context = create_offscreen_context().release();
  context->make_current();
  return *context;
}

const Volume& engine() {
  static const Volume volume = read_volume((std::filesystem::path(LAMINA_DATA_DIR) / "ct_engine_256x256x128_u8.vti").string());
  return volume;
}

double timed_frame(Context& context, VolumeRenderer& renderer, const Camera& camera, const RenderParams& params) {
  context.finish();
  const auto start = std::chrono::steady_clock::now();
  renderer.draw(camera, params);
  context.finish();
  return milliseconds_since(start);
}

double samples_taken(VolumeRenderer& renderer, const Camera& camera, RenderParams params) {
  params.count_samples = true;
  return double(renderer.draw(camera, params).samples);
}

void BM_Slice3dEngineVsFullScreenQuads(benchmark::State& state) {
  Context& context = bench_context();
  const Volume& volume = engine();
  auto renderer = make_renderer(RenderMode::slice3d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(resolve_transfer_function("ct-bone", volume));
  RenderParams params;  // 2 slices per voxel by default
  params.skip_empty_space = false;
  params.early_termination = false;
  const Camera oblique = make_volume_camera(volume, {.azimuth = 30, .elevation = 20, .width = 512, .height = 512});
  // The same view direction zoomed 6x: the viewport (half-height R/6 = 32)
  // lies inside nearly every slice's cross-section, so the slices are
  // full-screen quads sampling the texture along the same oblique planes
  // (an axis view would sample texture rows in cache order and flatter the baseline).
  const Camera quads =
      make_volume_camera(volume, {.azimuth = 30, .elevation = 20, .zoom = 6, .width = 512, .height = 512});
  timed_frame(context, *renderer, oblique, params);  // warm-up: shader compile, uploads
  timed_frame(context, *renderer, quads, params);
  const double oblique_samples = samples_taken(*renderer, oblique, params);
  const double quad_samples = samples_taken(*renderer, quads, params);

  std::vector<double> oblique_ms, oblique_rate, quad_ms, quad_rate;
  for (auto _ : state) {
    const double a = timed_frame(context, *renderer, oblique, params);
    const double b = timed_frame(context, *renderer, quads, params);
    oblique_ms.push_back(a);
    oblique_rate.push_back(oblique_samples / a * 1e3);
    quad_ms.push_back(b);
    quad_rate.push_back(quad_samples / b * 1e3);
    state.SetIterationTime((a + b) * 1e-3);
  }
  state.SetLabel(volume.source + " 512x512, 2 slices/voxel, " + context.gl_renderer());
  state.counters["frame_ms"] = median(oblique_ms);
  state.counters["samples"] = oblique_samples;
  state.counters["samples_per_s"] = median(oblique_rate);
  state.counters["quad_frame_ms"] = median(quad_ms);
  state.counters["quad_samples_per_s"] = median(quad_rate);
  state.counters["slicing_overhead"] = 1.0 - median(oblique_rate) / median(quad_rate);
}

BENCHMARK(BM_Slice3dEngineVsFullScreenQuads)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(7);

}  // namespace
}  // namespace lamina

BENCHMARK_MAIN();
