// VolPack (Lacroute's shear-warp library, Debian's libvolpack1) as a peer of
// lamina bench: the same volume, transfer function, SPEC 4 camera and image
// size through its C API, pre-classified (vpClassifyVolume, timed apart) and
// rendered with vpRenderClassifiedVolume, on one core as it comes.
//
// What VolPack is given:
//   - each voxel as one 16-bit field (its stored value, shifted to start at
//     0): VolPack's lookup shader indexes its colour table by a 2-byte field;
//   - opacity a(x) per value, corrected as SPEC 2 for the stretch of ray
//     VolPack's samples stand for, one per voxel slice of the principal axis:
//     alpha = 1 - (1 - a)^(L / d0), L = spacing_w / |forward_w|;
//   - colour c(x) per value (0..255, as VolPack's shade tables hold it), unshaded;
//   - the camera: VolPack maps voxel coordinates v (voxel i at v = i) to
//     object coordinates (v - n / 2) / max(n) (vp_view.c), so the model
//     matrix takes those to lamina's volume frame, where sample i sits at
//     (i + 0.5) spacing, and the view and projection are the SPEC camera's.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <memory>
#include <vector>

#include "lamina/bench/bench.h"
#include "lamina/common/error.h"

#ifdef LAMINA_VOLPACK
#include <volpack.h>
#endif

namespace lamina::bench {

#ifdef LAMINA_VOLPACK

namespace {

struct ContextDeleter {
  void operator()(vpContext* vpc) const { vpDestroyContext(vpc); }
};

void check(vpContext* vpc, vpResult result, const char* what) {
  if (result != VP_OK)
    throw_bad_input("VolPack", std::string(what) + ": " + vpGetErrorString(vpGetError(vpc)));
}

// A row-major 4x4 VolPack matrix from a glm (column-major) one.
void to_volpack(const glm::dmat4& m, vpMatrix4 out) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[r][c] = m[c][r];
}

}  // namespace

std::optional<std::string> volpack_unavailable(const Volume& volume, const Camera& camera) {
  // vpWindow(VP_PERSPECTIVE) returns VPERROR_BAD_OPTION: VolPack 1.0 projects in parallel only.
  if (camera.perspective) return "VolPack draws parallel projections only (vpWindow refuses VP_PERSPECTIVE)";
  if (volume.type == VoxelType::f32) return "VolPack classifies integer values (f32 volume)";
  const double shift = volume.stored_range.min < 0 ? -volume.stored_range.min : 0;
  if (volume.stored_range.max + shift > 65535) return "VolPack's fields hold 16 bits; the values span more";
  return std::nullopt;
}

VolpackFrame render_volpack(const Volume& volume, const TransferFunction& tf, const Camera& world_camera,
                            int frames) {
  if (auto why = volpack_unavailable(volume, world_camera)) throw_bad_input(volume.source, *why);
  const Camera camera = camera_in_volume_frame(world_camera, volume);
  const glm::ivec3 n = volume.dims;
  const double shift = volume.stored_range.min < 0 ? -volume.stored_range.min : 0;
  const int max_value = int(std::lround(volume.stored_range.max + shift));

  // Step 1: the voxels as 16-bit fields.
  std::vector<uint16_t> voxels(size_t(volume.voxel_count()));
  size_t index = 0;
  for (int64_t k = 0; k < n.z; ++k)
    for (int64_t j = 0; j < n.y; ++j)
      for (int64_t i = 0; i < n.x; ++i) voxels[index++] = uint16_t(std::lround(stored_value(volume, i, j, k) + shift));

  std::unique_ptr<vpContext, ContextDeleter> context(vpCreateContext());
  vpContext* vpc = context.get();
  check(vpc, vpSetVolumeSize(vpc, n.x, n.y, n.z), "volume size");
  check(vpc, vpSetVoxelSize(vpc, 2, 1, 1, 1), "voxel size");
  check(vpc, vpSetVoxelField(vpc, 0, 2, 0, max_value), "voxel field");
  check(vpc, vpSetRawVoxels(vpc, voxels.data(), int(voxels.size() * 2), 2, 2 * n.x, 2 * n.x * n.y), "voxels");

  // Step 2: opacity corrected for one sample per voxel slice of the principal
  // axis at this view, and colour, per stored value.
  const glm::dvec3 f = camera.forward / volume.spacing;
  const glm::dvec3 a = glm::abs(f);
  const int w = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  VolpackFrame frame;
  frame.sample_distance = volume.spacing[w] / std::abs(camera.forward[w]);
  const double d0 = opacity_unit_distance(tf, volume);
  std::vector<float> opacity(size_t(max_value) + 1), colors(3 * (size_t(max_value) + 1));
  for (int v = 0; v <= max_value; ++v) {
    const double x = (v - shift) * volume.rescale_slope + volume.rescale_intercept;
    const double alpha = std::min(opacity_at(tf, x), kMaxOpacity);
    opacity[size_t(v)] = float(-std::expm1(std::log1p(-alpha) * frame.sample_distance / d0));
    const glm::dvec3 c = color_at(tf, x);
    for (int ch = 0; ch < 3; ++ch) colors[3 * size_t(v) + size_t(ch)] = float(255 * c[ch]);  // VolPack colours are 0..255
  }
  check(vpc, vpSetClassifierTable(vpc, 0, 0, opacity.data(), int(opacity.size() * sizeof(float))), "classifier");
  check(vpc, vpSetLookupShader(vpc, 3, 1, 0, colors.data(), int(colors.size() * sizeof(float)), 0, nullptr, 0),
        "shader");
  check(vpc, vpSetd(vpc, VP_MIN_VOXEL_OPACITY, 1.0 / 1024), "minimum voxel opacity");
  check(vpc, vpSetd(vpc, VP_MAX_RAY_OPACITY, 1.0 - 1.0 / 4096), "maximum ray opacity");
  const auto classify_start = std::chrono::steady_clock::now();
  check(vpc, vpClassifyVolume(vpc), "classifying");
  frame.classify_ms = milliseconds_since(classify_start);

  // Step 3: the camera. Model: object -> voxel coordinates -> the volume's frame.
  const double largest = std::max({n.x, n.y, n.z});
  glm::dmat4 model(1.0);
  for (int c = 0; c < 3; ++c) {
    model[c][c] = volume.spacing[c] * largest;
    model[3][c] = volume.spacing[c] * (0.5 * n[c] + 0.5);
  }
  vpMatrix4 m;
  check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "matrix");
  to_volpack(model, m);
  check(vpc, vpSetMatrix(vpc, m), "model matrix");
  check(vpc, vpCurrentMatrix(vpc, VP_VIEW), "matrix");
  // VolPack's eye coordinates are left-handed (vp_view.c: the viewer looks
  // along +z), GL's right-handed camera looks along -z: flip z.
  to_volpack(glm::dmat4(glm::dvec4(1, 0, 0, 0), glm::dvec4(0, 1, 0, 0), glm::dvec4(0, 0, -1, 0), glm::dvec4(0, 0, 0, 1)) *
                 view_matrix(camera),
             m);
  check(vpc, vpSetMatrix(vpc, m), "view matrix");
  check(vpc, vpCurrentMatrix(vpc, VP_PROJECT), "matrix");
  check(vpc, vpIdentityMatrix(vpc), "projection");
  const double half_width = camera.half_height * camera.aspect(), depth = 4 * glm::length(volume.extent()) +
                                                                          glm::length(camera.eye);
  check(vpc, vpWindow(vpc, VP_PARALLEL, -half_width, half_width, -camera.half_height, camera.half_height, -depth, depth),
        "window");

  // Step 4: the frames, then the last one's image (rows bottom to top, colour premultiplied).
  std::vector<uint8_t> pixels(size_t(camera.width) * size_t(camera.height) * 4);
  check(vpc, vpSetImage(vpc, pixels.data(), camera.width, camera.height, camera.width * 4, VP_RGBA), "image");
  std::vector<double> ms, cpu;
  for (int i = 0; i < std::max(frames, 1); ++i) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_ms();
    check(vpc, vpRenderClassifiedVolume(vpc), "rendering");
    cpu.push_back(process_cpu_ms() - cpu_start);
    ms.push_back(milliseconds_since(start));
  }
  frame.frame_ms = summarize_times(std::move(ms));
  frame.frame_cpu_ms = median(std::move(cpu));
  frame.image = Image(camera.width, camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const uint8_t* p = &pixels[(size_t(camera.height - 1 - y) * size_t(camera.width) + size_t(x)) * 4];
      frame.image.at(x, y) = glm::vec4(p[0], p[1], p[2], p[3]) / 255.0f;
    }
  return frame;
}

#else

std::optional<std::string> volpack_unavailable(const Volume&, const Camera&) {
  return "VolPack (libvolpack1-dev) was not found when lamina was built";
}

VolpackFrame render_volpack(const Volume& volume, const TransferFunction&, const Camera& camera, int) {
  throw_bad_input(volume.source, *volpack_unavailable(volume, camera));
}

#endif

}  // namespace lamina::bench
