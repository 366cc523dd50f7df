// The tables a frame samples besides the transfer table: opacity corrected
// for the sample distance, and the pre-integration table.
#include "lamina/render/slice3d/frame_plan.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/cpu.h"
#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/common/timing.h"
#include "lamina/geometry/screen_rect.h"
#include "lamina/geometry/slabs.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/page_fill.h"
#include "lamina/paging/page_stream.h"
#include "lamina/render/mip_resolve.h"
#include "lamina/render/uniforms.h"
#include "lamina/transfer/opacity_correction.h"
#include "lamina/volume/gradient.h"

namespace lamina {

void Slice3dRenderer::update_corrected_table(double sample_distance) {
  const std::pair<int, double> key{transfer_generation_, sample_distance};
  if (corrected_for_ == key) return;
  const bool categorical = transfer_.transfer_function().categorical;
  // Read without filtering where the table has kNearestRefine or more
  // entries per transfer-table step: llvmpipe's linear filter of the table
  // is a large share of an orthographic frame, and an entry then stands for
  // values at most 1/32 of a step away (a step is one 8-bit value, or at
  // most a quarter of the transfer function's narrowest feature:
  // transfer_table_size), below the accuracy table's bounds (lamina bench,
  // docs/accuracy.md). A table too long for that (wide data with fine
  // features) is filtered.
  constexpr int kNearestRefine = 16;
  CorrectedTableParams cp;
  cp.length = sample_distance;
  cp.refine = categorical ? 1 : 2 * kNearestRefine;
  cp.max_size = context_.capabilities().max_texture_size;
  const CorrectedTable table = make_corrected_table(transfer_.table(), cp);
  const bool nearest = categorical || table.refine >= kNearestRefine;
  if (!corrected_texture_) corrected_texture_ = create_texture();
  glBindTexture(GL_TEXTURE_1D, corrected_texture_.id());
  set_texture_sampling(GL_TEXTURE_1D, nearest ? GL_NEAREST : GL_LINEAR);
  glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, table.size(), 0, GL_RGBA, GL_FLOAT, table.entries.data());
  glBindTexture(GL_TEXTURE_1D, 0);
  check_gl("uploading the opacity-corrected transfer table");
  corrected_map_ = table_coordinate_map(table.range, table.size());
  corrected_for_ = key;
}

void Slice3dRenderer::update_preintegration(double sample_distance) {
  const std::pair<int, double> key{transfer_generation_, sample_distance};
  if (preintegrated_for_ == key) return;
  const TransferTable& table = transfer_.table();
  // The source table changes only with the transfer function; the slab table with the distance too.
  if (!preintegrated_for_ || preintegrated_for_->first != transfer_generation_) {
    preintegration_source_ = table.size() <= 256 ? table
                                                 : make_transfer_table(transfer_.transfer_function(), table.range,
                                                                       kPreintegrationTableSize, table.unit_distance);
    preintegration_prefix_ = make_opacity_prefix(preintegration_source_);
  }
  const PreintegrationTable slabs = make_preintegration_table(preintegration_source_, sample_distance);
  if (!preintegration_texture_) preintegration_texture_ = create_texture();
  glBindTexture(GL_TEXTURE_2D, preintegration_texture_.id());
  set_texture_sampling(GL_TEXTURE_2D, GL_LINEAR);
  // entries[back * size + front]: rows are the back scalar (texture y), columns the front (x).
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, slabs.size, slabs.size, 0, GL_RGBA, GL_FLOAT, slabs.entries.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  check_gl("uploading the pre-integration table");
  preintegrated_for_ = key;
  ++preintegration_builds_;
}

}  // namespace lamina
