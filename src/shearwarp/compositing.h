// The two passes of a shear-warp frame (GL-free): compositing the sample
// planes into the intermediate image, and warping it into the final image.
#pragma once

#include <algorithm>
#include <cstdint>

#include "lamina/geometry/camera.h"
#include "lamina/image/image.h"
#include "lamina/shearwarp/factorization.h"
#include "lamina/shearwarp/run_encoding.h"
#include "lamina/transfer/opacity_correction.h"
#include "lamina/transfer/shading.h"
#include "lamina/transfer/transfer_table.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct CompositeParams {
  const Volume* volume = nullptr;
  const ShearWarpView* view = nullptr;
  const AxisRuns* runs = nullptr;           // the principal axis's runs; null: visit every cell
  glm::ivec3 cells{1};                      // RunEncoding::cells()
  const TransferTable* table = nullptr;     // colour and extinction
  // Orthographic frames: the table corrected for the one stretch every
  // sample stands for (the sample distance); null: alpha = 1 - exp(-tau L) per sample.
  const CorrectedTable* corrected = nullptr;
  glm::dvec3 light{0.0, 0.0, -1.0};         // orthographic: the view direction, volume frame, unit
  bool shading = false;
  ShadingParams shading_params;
  double gradient_threshold = 0;
  bool mip = false;
  double unit_distance = 1;                 // d0, to turn MIP's extinction back into opacity
  bool early_termination = true;
  int threads = 0;
};

// A rectangle of intermediate pixels, inclusive; empty when x1 < x0.
struct PixelBounds {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool empty() const { return x1 < x0 || y1 < y0; }
};
// The smallest rectangle holding both.
inline PixelBounds merged(const PixelBounds& a, const PixelBounds& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

// The premultiplied intermediate image (view.width x view.height, row b =
// intermediate scanline b), composited front to back into `image` (its
// buffer reused); `covered` gets the rectangle of its pixels with non-zero
// alpha, `samples` the samples classified. Scanlines are spread over the
// threads, each composited by one, so the image does not depend on their number.
void composite_intermediate(const CompositeParams& params, Image& image, PixelBounds& covered, int64_t& samples);

// The warp's filter: bilinear (2 x 2 taps) or Catmull-Rom (4 x 4 taps).
enum class WarpFilter { bilinear, catmull_rom };

// The final image, into `image` (its buffer reused, every pixel written):
// each pixel's ray met on the reference plane (warp_source) and the
// intermediate image read there with `filter` (zero outside, and wherever
// the taps miss `covered`), alpha clamped to [0, 1].
void warp_intermediate(const Image& intermediate, const PixelBounds& covered, const ShearWarpView& view,
                       const Camera& local_camera, WarpFilter filter, int threads, Image& image);

}  // namespace lamina
