// Shear-warp volume rendering on the CPU (GL-free; Lacroute and Levoy 1994),
// post-classified and resampled at the requested sample distance (Sweeney
// and Mueller 2002), so its images converge to the reference renderer's.
//
// A view is factorised into a shear along the volume's principal viewing
// axis, which makes every ray perpendicular to the slices of that axis, and
// a 2D warp of the resulting intermediate image into the final one
// (factorization.h). Slices are composited front to back into the
// intermediate image, one scanline at a time (compositing.h):
//   - the sample planes are spaced so that consecutive samples along a ray are
//     the requested sample distance apart, and sit between voxel slices where
//     they must (trilinear interpolation with weights constant over a plane);
//   - each sample interpolates the data, then classifies it through lamina's
//     transfer table with opacity corrected for the sample's own stretch of
//     ray, alpha = 1 - exp(-tau L) (SPEC 3);
//   - runs of cells the transfer function makes transparent are skipped
//     through a per-axis run-length encoding (run_encoding.h), and runs of
//     intermediate pixels that are already opaque through links along each
//     scanline (early ray termination), both together.
// The intermediate image is the voxel lattice of the principal slices up to
// one sample per voxel (so a frame's work follows the voxels, not the final
// image) and samples across the rays as densely as the planes sample along
// them above (factorization.h, intermediate_pixel); the warp resamples it
// bilinearly up to one sample per voxel and with a Catmull-Rom filter above,
// so the error falls as the rate rises in every direction.
//
//   ShearWarp renderer;
//   renderer.set_volume(std::make_shared<const Volume>(read_volume("head.nrrd")));
//   renderer.set_transfer_function(resolve_transfer_function("ct-skin-bone", volume));
//   const Image image = renderer.render(world_camera, ShearWarpParams{});
//
// A view it cannot factorise (the eye inside the volume's box, or so close
// to a face's plane that the intermediate image would be unbounded) and a
// volume whose encodings exceed the memory budget are refused with one line
// (a bad-input error), never drawn another way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "lamina/geometry/camera.h"
#include "lamina/image/image.h"
#include "lamina/shearwarp/compositing.h"
#include "lamina/shearwarp/run_encoding.h"
#include "lamina/transfer/opacity_correction.h"
#include "lamina/transfer/shading.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/transfer/transfer_table.h"
#include "lamina/volume/volume.h"

namespace lamina {

enum class WarpFilterChoice { by_rate, bilinear, catmull_rom };

struct ShearWarpParams {
  // The sample distance (geometry/slicing.h, resolve_sample_distance): --slices
  // N planes across the box along the view, or D world units; both 0: 2 per voxel.
  int64_t slices = 0;
  double sample_distance = 0;
  bool shading = false;
  ShadingParams shading_params;
  bool mip = false;
  bool skip_empty_space = true;   // skip runs of transparent cells
  bool early_termination = true;  // skip runs of opaque intermediate pixels
  // Intermediate pixels per final pixel along each side; 0: follow the
  // sample distance (factorization.h, FactorizeParams::oversample).
  double oversample = 0;
  // The warp's filter; by_rate: bilinear at one sample per voxel or fewer
  // (the intermediate image is the voxel lattice and the warp is most of the
  // frame, and the two filters' errors are close there), Catmull-Rom above
  // (where the rate asks for accuracy, and its error is the lower);
  // measured by `lamina bench --modes shear-warp` (docs/shear-warp.md).
  WarpFilterChoice warp_filter = WarpFilterChoice::by_rate;
  int threads = 0;                // 0: all cores
  // Bytes the run-length encodings may take (0: no limit): beyond it a frame is refused.
  int64_t memory_bytes = 0;
};

struct ShearWarpStats {
  int principal_axis = 2;          // 0 x, 1 y, 2 z (the volume's own axes)
  int intermediate_width = 0;
  int intermediate_height = 0;
  int64_t slices = 0;              // sample planes composited
  double sample_distance = 0;      // world units between samples along the view
  int64_t samples = 0;             // samples classified and composited
  int64_t encoding_bytes = 0;      // RunEncoding::bytes() after the frame
  int axes_encoded = 0;            // principal axes whose encoding exists
  int64_t bricks_reclassified = 0; // bricks whose cells the last transfer function change classified
  double classify_ms = 0;          // the last set_transfer_function's encoding work, and this frame's lazy axis
  double composite_ms = 0;
  double warp_ms = 0;
  WarpFilter warp_filter = WarpFilter::bilinear;
};

class ShearWarp {
 public:
  // The voxels are read in place (shared, never copied).
  void set_volume(std::shared_ptr<const Volume> volume);
  // Builds the transfer table and re-classifies the bricks the change can
  // affect; an unchanged function does nothing.
  void set_transfer_function(const TransferFunction& tf);
  // Renders with a world-space camera (make_volume_camera).
  Image render(const Camera& world_camera, const ShearWarpParams& params);
  // The same frame into `image`, whose buffer is reused when its size fits
  // (a viewer's frame allocates and clears nothing of the final image's size).
  void render(const Camera& world_camera, const ShearWarpParams& params, Image& image);

  const ShearWarpStats& stats() const { return stats_; }
  const RunEncoding& encoding() const { return encoding_; }
  const std::shared_ptr<const Volume>& volume() const { return volume_; }

 private:
  std::shared_ptr<const Volume> volume_;
  std::optional<TransferFunction> tf_;
  TransferTable table_;
  OpacityPrefix prefix_;
  CorrectedTable corrected_;  // for the last orthographic frame's sample distance
  RunEncoding encoding_;
  Image intermediate_;  // the last frame's, its buffer reused
  ShearWarpStats stats_;
  double pending_classify_ms_ = 0;
};

}  // namespace lamina
