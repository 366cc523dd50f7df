// The reference renderer on a 256^3 volume at 256 x 256: the cost of ground truth.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "lamina/reference/reference.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

// The aneurism CT (256^3, sparse vessels).
const Volume& bench_volume() {
  static const Volume volume = read_volume((std::filesystem::path(LAMINA_DATA_DIR) / "ct_aneurism_256x256x256_u8.vti").string());
  return volume;
}

void render(benchmark::State& state, const ReferenceParams& params) {
  const Volume& volume = bench_volume();
  const TransferFunction tf = resolve_transfer_function("", volume);
  const Camera camera =
      make_volume_camera(volume, {.azimuth = 30, .elevation = 20, .perspective = true, .width = 256, .height = 256});
  double covered = 0;
  for (auto _ : state) {
    const Image image = render_reference(volume, tf, camera, params);
    covered = covered_fraction(image);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.SetLabel(volume.source + ", tf " + tf.name);
  state.counters["covered"] = covered;
}

void BM_ReferenceEmissionAbsorption(benchmark::State& state) { render(state, ReferenceParams{}); }
void BM_ReferenceShaded(benchmark::State& state) {
  ReferenceParams params;
  params.shading = true;
  render(state, params);
}
void BM_ReferenceMip(benchmark::State& state) {
  ReferenceParams params;
  params.mip = true;
  render(state, params);
}

BENCHMARK(BM_ReferenceEmissionAbsorption)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_ReferenceShaded)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_ReferenceMip)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace lamina

BENCHMARK_MAIN();
