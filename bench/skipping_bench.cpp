// slice3d with and without what it can skip, side by side in one run
// (issue 5's speed targets), at 512 x 512 and 2 slices per voxel:
//   - the aneurism (256^3, sparse vessels): empty-space skipping on vs off;
//   - the engine with an opaque metal transfer function: early termination on vs off;
//   - the engine shaded vs unshaded.
// Each case reports the median of its repetitions and the work counters of
// its last frame (FrameStats).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>

#include "render/slice3d.h"
#include "volume/phantoms.h"
#include "volume/readers.h"

namespace lamina {
namespace {

Context& context() {
  static std::unique_ptr<Context> c = create_offscreen_context();
  c->make_current();
  return *c;
}

// A shared dataset, or a phantom of the same size when the data is absent.
const Volume& dataset(const std::string& name, const glm::ivec3& dims) {
  static std::map<std::string, Volume> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const std::filesystem::path path = std::filesystem::path(LAMINA_SHARED_DATA_DIR) / name;
    Volume v = std::filesystem::exists(path) ? read_volume(path.string()) : make_marschner_lobb({.dims = dims});
    it = cache.emplace(name, std::move(v)).first;
  }
  return it->second;
}

TransferFunction vessel_tf() {
  TransferFunction tf;
  tf.name = "vessels";
  tf.colors = {ColorPoint{0, {0.6, 0.1, 0.1}}, ColorPoint{120, {0.9, 0.4, 0.3}}, ColorPoint{255, {1.0, 1.0, 0.9}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{60, 0.0}, OpacityPoint{120, 0.3}, OpacityPoint{255, 0.8}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

TransferFunction metal_tf() {
  TransferFunction tf;
  tf.name = "metal";
  tf.colors = {ColorPoint{0, {0.3, 0.3, 0.35}}, ColorPoint{150, {0.75, 0.7, 0.65}}, ColorPoint{255, {1.0, 1.0, 1.0}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{90, 0.0}, OpacityPoint{130, 0.9}, OpacityPoint{255, 1.0}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

void render(benchmark::State& state, const Volume& volume, const TransferFunction& tf, const RenderParams& params) {
  Slice3dRenderer renderer(context());
  renderer.set_volume(volume);
  renderer.set_transfer_function(tf);
  const Camera camera =
      make_volume_camera(volume, {.azimuth = -35, .elevation = 25, .perspective = false, .width = 512, .height = 512});
  renderer.draw(camera, params);  // warm: programs, tables and buffers built once
  FrameStats stats;
  for (auto _ : state) {
    stats = renderer.draw(camera, params);  // returns once the frame's occlusion queries are done
  }
  state.SetLabel(volume.source + ", tf " + tf.name + ", " + context().gl_renderer());
  state.counters["slices"] = double(stats.slices);
  state.counters["triangles"] = double(stats.triangles);
  state.counters["bricks_drawn"] = double(stats.bricks_drawn);
  state.counters["bricks_total"] = double(stats.bricks_total);
  state.counters["fragments_shaded"] = double(stats.fragments_shaded);
  // Counting slows a frame, so the samples come from one more frame, untimed.
  RenderParams counted = params;
  counted.count_samples = true;
  stats = renderer.draw(camera, counted);
  state.counters["samples"] = double(stats.samples);
  state.counters["samples_skipped"] = double(stats.samples_skipped);
}

RenderParams skipping(bool skip, bool terminate, bool shading = false) {
  RenderParams params;
  params.skip_empty_space = skip;
  params.early_termination = terminate;
  params.shading = shading;
  return params;
}

const Volume& aneurism() { return dataset("ct_aneurism_256x256x256_u8.vti", {256, 256, 256}); }
const Volume& engine() { return dataset("ct_engine_256x256x128_u8.vti", {256, 256, 128}); }

void BM_AneurismNoSkip(benchmark::State& s) { render(s, aneurism(), vessel_tf(), skipping(false, false)); }
void BM_AneurismEmptySpaceSkipping(benchmark::State& s) { render(s, aneurism(), vessel_tf(), skipping(true, false)); }
void BM_AneurismSkipAndTerminate(benchmark::State& s) { render(s, aneurism(), vessel_tf(), skipping(true, true)); }
void BM_EngineMetalNoTermination(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(true, false)); }
void BM_EngineMetalEarlyTermination(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(true, true)); }
void BM_EngineMetalNoSkip(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(false, false)); }
void BM_EngineMetalTerminationOnly(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(false, true)); }
void BM_EngineUnshaded(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(true, true)); }
void BM_EngineShaded(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(true, true, true)); }
void BM_EngineUnshadedNoSkip(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(false, false)); }
void BM_EngineShadedNoSkip(benchmark::State& s) { render(s, engine(), metal_tf(), skipping(false, false, true)); }

#define LAMINA_FRAME_BENCHMARK(f) \
  BENCHMARK(f)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)->Repetitions(5)->ReportAggregatesOnly(true)
LAMINA_FRAME_BENCHMARK(BM_AneurismNoSkip);
LAMINA_FRAME_BENCHMARK(BM_AneurismEmptySpaceSkipping);
LAMINA_FRAME_BENCHMARK(BM_AneurismSkipAndTerminate);
LAMINA_FRAME_BENCHMARK(BM_EngineMetalNoTermination);
LAMINA_FRAME_BENCHMARK(BM_EngineMetalEarlyTermination);
LAMINA_FRAME_BENCHMARK(BM_EngineMetalNoSkip);
LAMINA_FRAME_BENCHMARK(BM_EngineMetalTerminationOnly);
LAMINA_FRAME_BENCHMARK(BM_EngineUnshaded);
LAMINA_FRAME_BENCHMARK(BM_EngineShaded);
LAMINA_FRAME_BENCHMARK(BM_EngineUnshadedNoSkip);
LAMINA_FRAME_BENCHMARK(BM_EngineShadedNoSkip);

}  // namespace
}  // namespace lamina

BENCHMARK_MAIN();
