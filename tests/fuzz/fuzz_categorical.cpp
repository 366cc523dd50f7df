// libFuzzer target: a categorical preset on a fuzzed label volume. The first
// 8 bytes are a 2x2x2 u8 label volume, the rest a preset; placed on the
// volume (labels from its values or the annotations), it is rendered by the
// reference renderer's label path (4x4 pixels), whose colours and
// opacities must stay in [0, 1].
#include <cmath>
#include <string_view>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/volume.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 8) return 0;
  lamina::Volume volume;
  volume.dims = {2, 2, 2};
  volume.type = lamina::VoxelType::u8;
  volume.voxels = std::vector<uint8_t>(data, data + 8);
  volume.source = "fuzz.raw";
  lamina::update_stored_range(volume);
  const std::string_view json(reinterpret_cast<const char*>(data + 8), size - 8);
  lamina::TransferFunction tf;
  try {
    tf = lamina::place_on_volume(lamina::parse_transfer_function(json, "fuzz.json"), volume);
  } catch (const lamina::Error& e) {
    const std::string_view m = e.what();
    if (e.kind != lamina::ErrorKind::bad_input || m.find('\n') != std::string_view::npos) __builtin_trap();
    return 0;
  }
  if (tf.categorical) {
    // Every label value of the volume has a label or the NaN colour.
    for (uint8_t v : volume.voxels) {
      const glm::dvec3 c = lamina::color_at(tf, v);
      const lamina::Label* label = lamina::find_label(tf, v);
      if (label ? c != label->rgb : c != tf.nan_color) __builtin_trap();
    }
  }
  lamina::CameraParams camera;
  camera.width = camera.height = 4;
  lamina::ReferenceParams params;
  params.threads = 1;
  const lamina::Image image = lamina::render_reference(volume, tf, lamina::make_volume_camera(volume, camera), params);
  for (const glm::vec4& p : image.pixels)
    for (int k = 0; k < 4; k++)
      if (!(p[k] >= 0 && p[k] <= 1.0001f)) __builtin_trap();
  return 0;
}
