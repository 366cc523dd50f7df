// The paths a typical desktop GPU takes (gl/context.h, GlPaths), forced on
// llvmpipe or softpipe: no framebuffer fetch (early termination by depth
// marking), 8-bit data in R8 textures (QUANTISE) with no layout along the
// view, and a texture budget from GL_NVX_gpu_memory_info's answer
// (simulated): one texture where the budget holds the volume, pages where it
// does not, each against the reference within slice3d's bound.
#include <gtest/gtest.h>

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"
#include "lamina/render/page_pool.h"
#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

// The context's paths for one scope.
struct ScopedPaths {
  Context& context;
  GlPaths saved;
  ScopedPaths(Context& c, const GlPaths& paths) : context(c), saved(c.paths()) { c.set_paths(paths); }
  ~ScopedPaths() { context.set_paths(saved); }
};

GlPaths desktop_gpu(int64_t free_kb) {
  GlPaths paths;
  paths.framebuffer_fetch = false;
  paths.software_texels = false;
  paths.gpu_memory = GpuMemoryQuery::simulated;
  paths.simulated_free_kb = free_kb;
  return paths;
}

TEST(DesktopGpuPaths, TheMemoryQueryCanBeTurnedOffOrSimulated) {
  Context& context = test::shared_context(Backend::egl);
  const int64_t driver = gl_free_texture_memory_kb();
  {
    ScopedPaths off(context, GlPaths{.gpu_memory = GpuMemoryQuery::off});
    EXPECT_EQ(gl_free_texture_memory_kb(), 0);
  }
  {
    ScopedPaths simulated(context, desktop_gpu(123456));
    EXPECT_EQ(gl_free_texture_memory_kb(), 123456);
    EXPECT_FALSE(context.capabilities().framebuffer_fetch);
  }
  EXPECT_EQ(gl_free_texture_memory_kb(), driver);
  GlPaths parsed;
  parse_gpu_memory_query("2048", "--gpu-memory-query", parsed);
  EXPECT_EQ(parsed.gpu_memory, GpuMemoryQuery::simulated);
  EXPECT_EQ(parsed.simulated_free_kb, 2048 * 1024);
  for (const char* bad : {"", "-5", "0", "12x", "on"})
    EXPECT_THROW(parse_gpu_memory_query(bad, "--gpu-memory-query", parsed), Error) << bad;
}

struct GpuCase {
  const char* name;
  const char* file;
  const char* preset;  // or "engine"
  double azimuth, elevation;
  int size;
  double rmse;         // slice3d's bound on this view (slice3d_reference_test.cpp)
  int64_t texel_bytes; // R8 for 8-bit data, R16 for 16-bit
};

class DesktopGpu : public ::testing::TestWithParam<GpuCase> {};

TEST_P(DesktopGpu, MatchesTheReferenceInOneTextureAndPaged) {
  const GpuCase c = GetParam();
  const std::string path = test::data_file(c.file);
  const Volume volume = read_volume(path);
  const TransferFunction tf = std::string(c.preset) == "engine" ? test::engine_tf() : *make_preset(c.preset, volume);
  Context& context = test::shared_context(Backend::egl);
  const Camera camera = test::view_camera(volume, c.azimuth, c.elevation, c.size);
  const Image reference = render_reference(volume, tf, camera);
  const int64_t volume_kb = volume.voxel_count() * c.texel_bytes / 1024;
  // Free memory 4x the volume (a budget of 3/4 of it holds it whole), then half of it.
  for (const int64_t free_kb : {4 * volume_kb, volume_kb / 2}) {
    const bool paged = free_kb < volume_kb;
    ScopedPaths gpu(context, desktop_gpu(free_kb));
    Slice3dRenderer renderer(context);
    renderer.set_volume(volume);
    renderer.set_transfer_function(tf);
    const FrameStats stats = renderer.draw(camera, {});
    const ErrorMetrics e = compare_images(renderer.read_image(), reference);
    std::cout << c.name << (paged ? ", paged" : ", one texture") << " on desktop-GPU paths: RMSE " << e.rmse
              << ", max " << e.max_abs << ", texture bytes " << stats.texture_bytes << ", pages resident "
              << stats.pages_resident << "\n";
    EXPECT_FALSE(context.capabilities().framebuffer_fetch);
    EXPECT_EQ(renderer.paged(), paged);
    if (paged) {
      EXPECT_GT(stats.pages_resident, 0);
      EXPECT_LT(stats.texture_bytes, volume.voxel_count() * c.texel_bytes);  // at least one page slot
    } else {
      EXPECT_EQ(stats.texture_bytes, volume.voxel_count() * c.texel_bytes);  // not widened
    }
    EXPECT_LE(e.rmse, c.rmse);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shared, DesktopGpu,
    ::testing::Values(GpuCase{"engine", "ct_engine_256x256x128_u8.vti", "engine", -35, 25, 128, 2e-3, 1},
                      GpuCase{"head", "ct_head_vtk_headsq_64x64x93_i16.nrrd", "ct-skin-bone", 30, 15, 96, 2e-3, 2}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace lamina
