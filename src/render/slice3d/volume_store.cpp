// The volume store: the one texture or the page pool, its texel format and
// axes, and uploads in steps.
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

// A part in a texture of 16- or 32-bit texels (8-bit data as floats
// included), in one texture, filters through the PART shader variant
// (shaders/slice3d.frag.glsl, texture_point), whose texture has power-of-two
// sides; R8 textures filter with 8-bit weights, which the QUANTISE variant
// already makes the same in a texture of any size.
bool Slice3dRenderer::part_exact() const { return partial_ && texture_texel_bytes() > 1; }

// Sets texel_storage_ for this frame's textures; a change drops the textures held.
void Slice3dRenderer::choose_texel_format(int64_t budget) {
  TexelStorage storage = TexelStorage::native;
  switch (options_.texel_format) {
    case TexelFormat::automatic: {
      // Decided on the whole volume (a part's renderer holds its geometry),
      // so that every rank of a distributed frame decides as one process does.
      const Capabilities& caps = context_.capabilities();
      const TexelStorage wide = host_cpu_is_intel() ? TexelStorage::r32f : TexelStorage::r16;
      const int64_t wide_bytes = volume_.voxel_count() * int64_t(volume_texel_format(volume_, wide).texture_texel_bytes);
      if (caps.software_rasteriser && context_.paths().software_texels && options_.paging != Paging::always &&
          glm::all(glm::lessThanEqual(volume_.dims, glm::ivec3(caps.max_3d_texture_size))) &&
          wide_bytes <= std::min(kWidenedTextureBytes, budget))
        storage = wide;
      break;
    }
    case TexelFormat::native: break;
    case TexelFormat::r16: storage = TexelStorage::r16; break;
    case TexelFormat::float32: storage = TexelStorage::r32f; break;
  }
  if (storage == texel_storage_) return;
  volume_texture_.reset();
  pool_.reset();
  texel_storage_ = storage;
}

int64_t Slice3dRenderer::texture_texel_bytes() const {
  return int64_t(volume_texel_format(volume_, texel_storage_).texture_texel_bytes);
}

glm::ivec3 Slice3dRenderer::texture_dims() const {
  if (!part_exact()) return source_->dims;
  glm::ivec3 d(1);
  for (int a = 0; a < 3; ++a)
    while (d[a] < source_->dims[a]) d[a] *= 2;
  return d;
}

bool Slice3dRenderer::fits_one_texture(int64_t budget) const {
  if (options_.paging == Paging::always) return false;
  const int limit = context_.capabilities().max_3d_texture_size;
  const glm::ivec3 d = texture_dims();
  if (glm::any(glm::greaterThan(d, glm::ivec3(limit)))) return false;
  return int64_t(d.x) * d.y * d.z * texture_texel_bytes() <= budget;
}

void Slice3dRenderer::choose_texel_axes(const FramePlan& plan) {
  TexelAxes axes = kVolumeOrder;
  // R8 filters with 8-bit weights and rounds between its lerps, so their
  // order could move a value by an 8-bit step: it keeps the volume's order.
  const bool float_weights = volume_texel_format(volume_, texel_storage_).internal_format != GL_R8;
  if (options_.view_aligned_texture && context_.capabilities().software_rasteriser &&
      context_.paths().software_texels && float_weights)
    axes = view_aligned_axes(plan.frame.lattice.normal * glm::dvec3(volume_.dims) / plan.frame.box.extent(), texel_axes_);
  if (axes == texel_axes_) return;
  volume_texture_.reset();
  texel_axes_ = axes;
}

void Slice3dRenderer::prepare_textures(const FramePlan& plan, const RenderParams& params) {
  choose_texel_format(plan.texture_budget);
  if (params.preintegrated) update_preintegration(plan.d);
  if (uses_corrected_table(plan, params)) update_corrected_table(plan.d);
  ghost_ = ghost_voxels(volume_.spacing, plan.d, plan.widest, params);
  if (fits_one_texture(plan.texture_budget)) {
    pool_.reset();
    choose_texel_axes(plan);
    upload_texture_layers(INFINITY, std::chrono::steady_clock::now());
    return;
  }
  volume_texture_.reset();
  const int ghost = ghost_;
  if (pool_ && pool_->layout().ghost >= ghost) return;
  pool_.reset();
  PageLayoutParams lp;
  lp.page_size = (std::max(options_.page_size, 1) + options_.brick_size - 1) / options_.brick_size * options_.brick_size;
  lp.ghost = ghost;
  lp.max_texture_side = context_.capabilities().max_3d_texture_size;
  const int64_t side = lp.page_size + 2 * ghost;
  const int64_t slot_bytes = side * side * side * texture_texel_bytes();
  lp.max_slots = std::max<int64_t>(plan.texture_budget / slot_bytes, 1);
  if (options_.max_pages > 0) lp.max_slots = std::min(lp.max_slots, options_.max_pages);
  // A driver may refuse one texture that large though the budget allows it
  // (llvmpipe stops near 2 GiB, its tiles' padding included): fewer slots
  // until it takes them; the frame streams through a smaller pool.
  while (true) {
    try {
      pool_.emplace(volume_, make_page_layout(volume_.dims, volume_.spacing, lp), texel_storage_);
      return;
    } catch (const Error& e) {
      const int64_t slots = make_page_layout(volume_.dims, volume_.spacing, lp).capacity();
      if (e.kind != ErrorKind::gl || slots <= 1) throw;
      lp.max_slots = slots * 3 / 4;
    }
  }
}

namespace {

// The most texels a block of chunks uploads at once: upload_chunk_layers'
// step for a volume in memory.
constexpr uint64_t kChunkedUploadBytes = uint64_t(16) << 20;

// The one texture of a volume left in its chunks. allocate_volume_texture
// takes the type, rescale and source of its volume and checks that its
// voxels match its dims; a one-sample stand-in with the texture's size as
// `texels` allocates the same texture without decoding the volume
// (fits_one_texture has checked the texture's sides against the limit).
VolumeTexture allocate_chunked_texture(const Volume& volume, const Capabilities& caps, const glm::ivec3& texels,
                                       TexelStorage storage, const TexelAxes& axes) {
  Volume stand_in = volume_geometry(volume);
  stand_in.dims = glm::ivec3(1);
  stand_in.voxels = VoxelBuffer(std::vector<uint8_t>(voxel_size(volume.type), 0));
  return allocate_volume_texture(stand_in, caps, texels, storage, axes);
}

// Layers [z_begin, z_end) of the texture (along its z, volume axis axes[2];
// z_begin on a chunk boundary) filled from the chunks block by block: a
// block is whole chunks, the layers' full extent cut along the texture's y
// and then its x until its texels take at most `max_bytes` (one chunk at
// least). Each block's texels are fill_block_texels' (the conversion the
// volume's own voxels get), so only a block's decoded samples and texels are
// held at a time, never the whole volume.
void upload_chunked_layers(ChunkedVolume& chunks, const VolumeTexture& texture, int z_begin, int z_end,
                           uint64_t max_bytes) {
  const VolumeTexels format = volume_texel_format(chunks.geometry());
  const glm::ivec3 axes = texture.axes;
  // Sizes along the texture's axes: its texels, a chunk, a block.
  const glm::ivec3 size(texture.dims[axes[0]], texture.dims[axes[1]], texture.dims[axes[2]]);
  const glm::ivec3 chunk(chunks.chunk_dims()[axes[0]], chunks.chunk_dims()[axes[1]], chunks.chunk_dims()[axes[2]]);
  glm::ivec3 block(size.x, size.y, std::min(z_end, size.z) - z_begin);
  if (block.z <= 0) return;
  auto block_bytes = [&] { return uint64_t(block.x) * uint64_t(block.y) * uint64_t(block.z) * format.texel_bytes; };
  for (const int a : {1, 0}) {
    int count = (block[a] + chunk[a] - 1) / chunk[a];  // chunks along texture axis a
    while (count > 1 && block_bytes() > max_bytes) {
      count = (count + 1) / 2;
      block[a] = std::min(size[a], count * chunk[a]);
    }
  }
  std::vector<uint8_t> texels(block_bytes());
  glBindTexture(GL_TEXTURE_3D, texture.texture.id());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (int y = 0; y < size.y; y += block.y)
    for (int x = 0; x < size.x; x += block.x) {
      const glm::ivec3 at(x, y, z_begin), n = glm::min(block, size - at);
      glm::ivec3 lo, extent;  // the block along the volume's axes
      for (int a = 0; a < 3; ++a) {
        lo[axes[a]] = at[a];
        extent[axes[a]] = n[a];
      }
      fill_block_texels(chunks, lo, extent, texels.data(), axes);
      glTexSubImage3D(GL_TEXTURE_3D, 0, at.x, at.y, at.z, n.x, n.y, n.z, GL_RED, format.type, texels.data());
    }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("uploading " + chunks.geometry().source + " as a 3D texture");
}

}  // namespace

// Allocates the one texture and fills its layers until all are or the budget
// is spent: from the voxels, or for a volume left in its chunks from the
// chunks, a layer of chunks a step.
void Slice3dRenderer::upload_texture_layers(double budget_ms, std::chrono::steady_clock::time_point start) {
  ChunkedVolume* chunks = source_->voxels.empty() ? source_->chunks.get() : nullptr;
  if (!volume_texture_) {
    volume_texture_ =
        chunks ? allocate_chunked_texture(*source_, context_.capabilities(), texture_dims(), texel_storage_, texel_axes_)
               : allocate_volume_texture(*source_, context_.capabilities(), texture_dims(), texel_storage_, texel_axes_);
    uploaded_layers_ = 0;
  }
  // At least one step, so any budget makes progress. A block of chunks
  // holds no more samples than a block of the full pass (chunk_block_bytes).
  const int step = chunks ? chunks->chunk_dims()[texel_axes_[2]] : upload_chunk_layers(*source_, texel_axes_[2]);
  const int layers = volume_texture_->layers();
  for (bool first = true; uploaded_layers_ < layers && (first || milliseconds_since(start) < budget_ms); first = false) {
    const int end = std::min(layers, uploaded_layers_ + step);
    if (chunks)
      upload_chunked_layers(*chunks, *volume_texture_, uploaded_layers_, end,
                            std::min<uint64_t>(kChunkedUploadBytes, chunk_block_bytes(chunks->cache_capacity())));
    else
      upload_volume_layers(*source_, *volume_texture_, uploaded_layers_, end);
    uploaded_layers_ = end;
  }
}

double Slice3dRenderer::upload_step(const Camera& world_camera, const RenderParams& params, double budget_ms) {
  if (!source_ || !transfer_.ready())
    throw_gl("slice3d", "upload_step() before set_volume() and set_transfer_function()");
  const auto start = std::chrono::steady_clock::now();
  context_.make_current();
  const FramePlan plan = plan_frame(world_camera, params);
  choose_texel_format(plan.texture_budget);
  if (fits_one_texture(plan.texture_budget)) {
    pool_.reset();
    choose_texel_axes(plan);
    upload_texture_layers(budget_ms, start);
    return double(uploaded_layers_) / double(std::max(volume_texture_->layers(), 1));
  }
  prepare_textures(plan, params);
  return upload_visible_pages(plan, params, budget_ms, start);
}

// The frame's distinct pages in drawing order, as many as the pool holds:
// those resident are kept for this step, the others uploaded while the
// budget lasts (one at least). The fraction of them resident afterwards.
double Slice3dRenderer::upload_visible_pages(const FramePlan& plan, const RenderParams& params, double budget_ms,
                                             std::chrono::steady_clock::time_point start) {
  FrameStats stats;
  const std::vector<DrawBox> boxes = visible_boxes(plan, params, stats);
  std::vector<uint8_t> seen(size_t(pool_->layout().pages.count()), 0);
  const int64_t capacity = pool_->layout().capacity();
  int64_t wanted = 0, resident = 0;
  const int64_t uploads = pool_->uploads;
  ++page_stamp_;
  for (const DrawBox& box : boxes) {
    if (seen[size_t(box.page)] || wanted == capacity) continue;
    seen[size_t(box.page)] = 1;
    ++wanted;
    if (pool_->holds(box.page) || pool_->uploads == uploads || milliseconds_since(start) < budget_ms) {
      pool_->place(*source_, box.page, page_stamp_);
      ++resident;
    }
  }
  return wanted == 0 ? 1.0 : double(resident) / double(wanted);
}

void Slice3dRenderer::place_pages(std::vector<DrawBox>& run, FrameStats& stats) {
  if (!pool_) return;
  const int64_t uploads = pool_->uploads;
  ++page_stamp_;
  // The run's resident pages are claimed first, so that filling its missing
  // ones recycles only slots the run does not use: in drawing order, with a
  // frame larger than the pool, least-recently-used recycling would evict
  // each page just before the run reaches it, and every frame would upload
  // nearly all of its pages again.
  for (const DrawBox& box : run)
    if (pool_->holds(box.page)) pool_->place(*source_, box.page, page_stamp_, source_first_);
  for (DrawBox& box : run) {
    const int64_t slot = pool_->place(*source_, box.page, page_stamp_, source_first_);
    if (slot < 0) throw_gl("slice3d", "a run of boxes needs more pages than the pool holds");
    box.texel_offset = glm::vec3(pool_->layout().texel_offset(box.page, slot));
  }
  stats.pages_uploaded += pool_->uploads - uploads;
}

}  // namespace lamina
