#include "lamina/shearwarp/shear_warp.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "lamina/common/error.h"
#include "lamina/common/timing.h"
#include "lamina/geometry/slicing.h"
#include "lamina/shearwarp/compositing.h"
#include "lamina/shearwarp/factorization.h"
#include "lamina/volume/gradient.h"

namespace lamina {

namespace {

std::string mib(int64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB"; }

}  // namespace

void ShearWarp::set_volume(std::shared_ptr<const Volume> volume) {
  if (!volume) throw_usage("volume", "no volume given");
  volume_ = std::move(volume);
  tf_.reset();
  const auto start = std::chrono::steady_clock::now();
  encoding_.reset(volume_);
  pending_classify_ms_ = milliseconds_since(start);
}

void ShearWarp::set_transfer_function(const TransferFunction& tf) {
  if (!volume_) throw_usage("volume", "set_transfer_function() before set_volume()");
  if (tf_ && same_transfer_function(*tf_, tf)) return;
  if (tf.categorical)
    throw_bad_input(tf.name.empty() ? "transfer function" : tf.name,
                    "is categorical: shear-warp interpolates values and cannot keep labels apart (use --mode slice3d)");
  const auto start = std::chrono::steady_clock::now();
  table_ = make_transfer_table(tf, *volume_);
  if (table_.size() < 1) throw_bad_input(tf.name.empty() ? "transfer function" : tf.name, "gives an empty table");
  prefix_ = make_opacity_prefix(table_);
  corrected_ = {};
  stats_.bricks_reclassified = encoding_.classify(table_, prefix_);
  tf_ = tf;
  pending_classify_ms_ += milliseconds_since(start);
}

Image ShearWarp::render(const Camera& world_camera, const ShearWarpParams& params) {
  Image image;
  render(world_camera, params, image);
  return image;
}

void ShearWarp::render(const Camera& world_camera, const ShearWarpParams& params, Image& image) {
  if (!volume_ || !tf_) throw_usage("volume", "render() before set_volume() and set_transfer_function()");
  const Volume& volume = *volume_;
  const Camera camera = camera_in_volume_frame(world_camera, volume);
  ShearWarpStats stats;
  stats.bricks_reclassified = stats_.bricks_reclassified;

  // Step 1: the factorisation at the requested sample distance.
  FactorizeParams fp;
  fp.sample_distance = resolve_sample_distance(volume.local_box(), volume.spacing, camera.forward,
                                               {params.slices, params.sample_distance});
  fp.oversample = params.oversample;
  const ShearWarpView view = factorize_view(camera, volume, fp);
  stats.principal_axis = view.principal_axis;
  stats.intermediate_width = view.width;
  stats.intermediate_height = view.height;
  stats.slices = view.planes();
  stats.sample_distance = fp.sample_distance;

  // Step 2: the principal axis's runs (built now if this is its first view
  // since the transfer function changed), within the memory budget.
  const auto classify_start = std::chrono::steady_clock::now();
  const AxisRuns* runs = nullptr;
  if (params.skip_empty_space && !params.mip) runs = &encoding_.axis(view.principal_axis, params.threads);
  stats.classify_ms = pending_classify_ms_ + milliseconds_since(classify_start);
  pending_classify_ms_ = 0;
  stats.encoding_bytes = encoding_.bytes();
  stats.axes_encoded = encoding_.axes_built();
  if (params.memory_bytes > 0 && stats.encoding_bytes > params.memory_bytes)
    throw_bad_input(volume.source, "shear-warp's run-length encodings take " + mib(stats.encoding_bytes) +
                                       ", beyond the memory budget of " + mib(params.memory_bytes) +
                                       " (raise --memory, or use --mode slice3d, which pages)");

  // Step 3: composite the planes into the intermediate image.
  const auto composite_start = std::chrono::steady_clock::now();
  CompositeParams cp;
  cp.volume = &volume;
  cp.view = &view;
  cp.runs = runs;
  cp.cells = encoding_.cells();
  cp.table = &table_;
  if (!view.perspective && !params.mip) {
    if (corrected_.length != fp.sample_distance || corrected_.entries.empty())
      corrected_ = make_corrected_table(table_, {fp.sample_distance});
    cp.corrected = &corrected_;
  }
  cp.light = camera.forward;
  cp.shading = params.shading && !params.mip;
  cp.shading_params = params.shading_params;
  cp.gradient_threshold = gradient_threshold(volume);
  cp.mip = params.mip;
  cp.unit_distance = table_.unit_distance;
  cp.early_termination = params.early_termination;
  cp.threads = params.threads;
  PixelBounds covered;
  composite_intermediate(cp, intermediate_, covered, stats.samples);
  stats.composite_ms = milliseconds_since(composite_start);

  // Step 4: warp it into the final image.
  const auto warp_start = std::chrono::steady_clock::now();
  const double smallest_spacing = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  stats.warp_filter = params.warp_filter == WarpFilterChoice::bilinear      ? WarpFilter::bilinear
                      : params.warp_filter == WarpFilterChoice::catmull_rom ? WarpFilter::catmull_rom
                      : fp.sample_distance >= smallest_spacing              ? WarpFilter::bilinear
                                                                            : WarpFilter::catmull_rom;
  warp_intermediate(intermediate_, covered, view, camera, stats.warp_filter, params.threads, image);
  stats.warp_ms = milliseconds_since(warp_start);
  stats_ = stats;
}

}  // namespace lamina
