// slice3d: view-aligned slices through a 3D texture (Cullip & Neumann 1993,
// Wilson et al. 1994), drawn as slabs.
//
// Every frame: the view direction in the volume's frame, the sample distance
// (resolve_sample_distance), the world-anchored lattice planes that cut the
// box (plan_slice_frame), and their slabs (geometry/slabs.h): runs of
// planes_per_slab planes, one polygon per slab and box, in one vertex
// buffer. For each pixel of a slab polygon the fragment shader
// (shaders/slice3d.frag.glsl) takes its ray's samples on those planes inside
// the box, classifies them with the transfer table (or the pre-integration
// table), corrects opacity for the ray's real step, composites them in
// registers and blends once. One fragment and one blend per plane, the
// textbook way, costs about twice as much on llvmpipe for the same image.
//
// What a frame skips (RenderParams::skip_empty_space, early_termination):
// - Empty space: the volume is cut into bricks (geometry/bricks.h) whose
//   value ranges are found once per volume; a brick whose range is
//   transparent for the transfer function (OpacityPrefix, O(1)) or that lies
//   outside the view frustum is not drawn. The rest are merged into the
//   boxes of a k-d tree (geometry/brick_tree.h, rebuilt only when the bricks
//   drawn change) and drawn in its front-to-back order; every sample
//   belongs to one box, so skipping changes which samples are taken only
//   where they are transparent, and the image only by float rounding.
// - Work per sample: a fragment finds the run of its planes inside its box
//   once; the planes 1.5 d or more inside the ray's chord all stand for the
//   stretch d, and in an orthographic frame they read their opacity from a
//   table corrected for d (transfer/opacity_correction.h) instead of
//   evaluating exp.
// - Early ray termination: the slabs are composited front to back ("under")
//   and a ray stops where its pixel's opacity exceeds 1 - kTerminationEpsilon.
//   How a fragment learns it is the TerminationTest: it reads its pixel
//   (framebuffer fetch), or every termination_interval planes a full-screen
//   pass writes depth 0 where the pixel is opaque and the depth test rejects
//   later fragments there (depth marking). What a terminated pixel leaves
//   out is at most (1 - A) <= epsilon per channel (premultiplied colour
//   never exceeds opacity).
// - Work a scene does not ask for: the volume's texture (or page pool) is
//   made on the first frame, gradients are central differences in the
//   shader (no gradient texture), the pre-integration table only for --preintegrated (and
//   again only when the transfer function or the sample distance changes),
//   the transfer table only when the function changes.
//
// Volumes of any size (render/page_pool.h, paging/): a volume that fits one
// 3D texture within the texture budget is one texture; any other (a side
// past GL_MAX_3D_TEXTURE_SIZE, more bytes than the budget, or
// Slice3dOptions::paging = always) is cut into pages held in a pool of
// slots. Every box then lies in one page (the tree splits at page lines) and samples
// its page's slot (through its texel offset), empty pages are never
// uploaded and resident pages stay across frames (least recently used are
// recycled first). When the visible pages do not fit the pool, the frame is
// drawn as runs of boxes in visibility order, each run's pages uploaded
// before it is drawn (paging/page_stream.h). Both paths take the same
// samples with the same values, so they give the same image, but for float
// rounding and, where depth marking ends rays, its epsilon (a box cut at a
// page ends a ray's compositing within a slab at another sample).
//
// A frame is a list of steps (draw): plan_frame, prepare_textures,
// visible_boxes, then per run of pages place_pages and draw_run between
// begin_compositing and finish_compositing, then read_counters.
//
// FrameStats: bricks_total is the grid's brick count, bricks_drawn those
// drawn (all of them without skipping); slabs the slab polygons;
// fragments_shaded the slab fragments that passed the depth test (a
// GL_SAMPLES_PASSED query). With RenderParams::count_samples, samples counts
// the ray samples taken (an atomic counter; early fragment tests keep
// terminated pixels uncounted) and samples_skipped what a frame without
// skipping or termination takes beyond them (the whole box's cross-sections
// in pixels, exact but for the polygons' edges).
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "lamina/geometry/brick_tree.h"
#include "lamina/geometry/bricks.h"
#include "lamina/gl/resources.h"
#include "lamina/render/page_pool.h"
#include "lamina/render/render_target.h"
#include "lamina/render/renderer.h"
#include "lamina/render/slice3d/options.h"
#include "lamina/render/slice_frame.h"
#include "lamina/render/transfer_texture.h"
#include "lamina/render/volume_texture.h"
#include "lamina/transfer/preintegration.h"

namespace lamina {

// Distributed rendering (src/distributed): a part of a volume. The renderer
// keeps the whole volume's geometry, brick grid and brick ranges, so the
// camera, plane lattice, classification and box where rays enter and leave
// are the whole's, and samples only `samples`: the whole's samples [first,
// first + samples->dims), which must hold the voxels of the owned bricks
// (RenderParams::owned_bricks, required with a part) and
// slice3d_ghost_voxels more on every side, clamped to the volume.
struct VolumePart {
  Volume geometry;                        // the whole volume (its voxels are not used); stored_range the whole's
  std::shared_ptr<const Volume> samples;  // the part's samples, of the whole's type
  glm::ivec3 first{0};
  std::vector<BrickRange> ranges;         // the whole's brick ranges (volume_brick_ranges, brick_layer_ranges)
};

// The voxels a frame with these settings samples beyond the boxes it draws:
// 1 for a trilinear sample, 2 for its gradient (one voxel either side); a
// pre-integrated sample also fetches the next plane's point, up to
// d / cos(theta) on. Pages carry this many ghost voxels; a VolumePart needs them.
int slice3d_ghost_voxels(const Volume& volume, const Camera& world_camera, const RenderParams& params);

class Slice3dRenderer final : public VolumeRenderer {
 public:
  explicit Slice3dRenderer(Context& context, const Slice3dOptions& options = {});
  ~Slice3dRenderer() override;

  RenderMode mode() const override { return RenderMode::slice3d; }
  // Keeps a copy of the voxels (pages are filled from them);
  // share_volume keeps the caller's instead.
  void set_volume(const Volume& volume) override;
  void share_volume(std::shared_ptr<const Volume> volume) override {
    share_volume(std::move(volume), std::vector<BrickRange>{});
  }
  // With the brick ranges of brick_grid(volume).
  void share_volume(std::shared_ptr<const Volume> volume, std::vector<BrickRange> ranges) override;
  void share_volume_with_progress(std::shared_ptr<const Volume> volume, const ProgressFn& progress) override;
  BrickGrid brick_grid(const Volume& volume) const {
    return make_brick_grid(volume.dims, volume.spacing, options_.brick_size);
  }
  bool holds_shared_volume() const override { return source_ != nullptr && !source_is_copy_; }
  // Holds only `part.samples` of the volume (see VolumePart).
  void share_volume_part(VolumePart part);
  void set_transfer_function(const TransferFunction& tf) override;
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override;
  // After a MIP frame: per pixel, r = the maximum's transfer-table coordinate
  // and a = 1 where the ray met a sample (0: it met none), row 0 at the top.
  // Distributed MIP composites these maxima (src/distributed).
  Image read_mip_maximum();
  unsigned color_texture() const override { return target_.color_texture(); }
  // Uploads the one texture a chunk of layers at a time, or the view's
  // visible pages until the pool is full.
  double upload_step(const Camera& world_camera, const RenderParams& params, double budget_ms) override;

  // How often each lazily built table was built (tests check nothing is rebuilt needlessly).
  int preintegration_builds() const { return preintegration_builds_; }
  // Whether the last frame sampled the page pool rather than one texture.
  bool paged() const { return bool(pool_); }
  // The one texture's axes for the last frame (Slice3dOptions::view_aligned_texture).
  TexelAxes texel_axes() const { return texel_axes_; }

 private:
  // GL occlusion queries (GL_SAMPLES_PASSED), one per draw of a frame, read
  // once the frame is submitted; deleted with the renderer.
  struct QueryPool {
    std::vector<GLuint> ids;
    QueryPool() = default;
    QueryPool(const QueryPool&) = delete;
    QueryPool& operator=(const QueryPool&) = delete;
    ~QueryPool();
    GLuint at(size_t i);  // creates queries as needed
  };

  struct FramePlan;
  struct DrawBox;
  FramePlan plan_frame(const Camera& world_camera, const RenderParams& params) const;
  void prepare_textures(const FramePlan& plan, const RenderParams& params);
  void upload_texture_layers(double budget_ms, std::chrono::steady_clock::time_point start);
  double upload_visible_pages(const FramePlan& plan, const RenderParams& params, double budget_ms,
                              std::chrono::steady_clock::time_point start);
  std::vector<DrawBox> visible_boxes(const FramePlan& plan, const RenderParams& params, FrameStats& stats);
  void begin_compositing(const FramePlan& plan, const RenderParams& params);
  void place_pages(std::vector<DrawBox>& run, FrameStats& stats);
  void draw_run(const FramePlan& plan, const RenderParams& params, const std::vector<DrawBox>& run, bool last_run,
                FrameStats& stats);
  void finish_compositing(const FramePlan& plan, const RenderParams& params, FrameStats& stats);
  void read_counters(const FramePlan& plan, const RenderParams& params, FrameStats& stats);

  void adopt_geometry(const Volume& volume);
  bool part_exact() const;
  // The one texture's axes for this frame's rays: laid out again, whole, when they change.
  void choose_texel_axes(const FramePlan& plan);
  void choose_texel_format(int64_t budget);
  double leaf_volume_cost(const FramePlan& plan) const;
  int64_t texture_texel_bytes() const;
  glm::ivec3 texture_dims() const;
  bool fits_one_texture(int64_t budget) const;
  void update_preintegration(double sample_distance);
  bool uses_corrected_table(const FramePlan& plan, const RenderParams& params) const;
  void update_corrected_table(double sample_distance);
  // Which bricks the transfer function leaves non-empty; a pre-integrated
  // slab also reaches the neighbours at offsets [reach_lo, reach_hi].
  struct BrickClassKey {
    int transfer_generation = -1;
    bool preintegrated = false;
    glm::ivec3 reach_lo{0};
    glm::ivec3 reach_hi{0};
    bool operator==(const BrickClassKey&) const = default;
  };
  const std::vector<uint8_t>& classify_bricks(const BrickClassKey& key);
  void use_slice_program(const FramePlan& plan, const RenderParams& params);
  void upload_occupancy();
  bool trims() const;
  bool trims_cells(const FramePlan& plan, const RenderParams& params) const;
  void upload_cell_occupancy();
  void bind_termination_target(int width, int height);
  void mark_terminated_pixels(const glm::ivec4& scissor);

  Context& context_;
  Slice3dOptions options_;
  bool fetch_termination_ = false;        // options_.termination_test resolved for the context
  bool shader_filtering_ = false;         // the volume filtered in the shader (Context::shader_filtering)
  std::shared_ptr<const Volume> source_;  // the voxels, which textures and pages are filled from
  bool source_is_copy_ = false;           // set_volume's own copy, not the caller's
  bool partial_ = false;                  // source_ is a VolumePart's samples
  glm::ivec3 source_first_{0};            // the whole's sample that is source_'s sample 0
  int ghost_ = 1;                         // the ghost voxels the frame being drawn samples
  Volume volume_;                     // the volume's geometry and type (no voxels)
  std::optional<VolumeTexture> volume_texture_;  // the one-texture path
  int uploaded_layers_ = 0;           // z-layers of volume_texture_ filled so far
  std::optional<PagePool> pool_;      // the paged path
  uint64_t page_stamp_ = 0;           // the current run of pages (paging/page_table.h)
  double gradient_threshold_ = 0;
  TransferTexture transfer_;
  int transfer_generation_ = 0;       // counts transfer-table rebuilds: the key of what derives from it

  // Empty-space skipping: the brick grid and ranges (per volume), the
  // classification (per transfer function and mode).
  BrickGrid grid_;
  std::vector<BrickRange> ranges_;
  std::vector<uint8_t> occupied_;
  std::optional<BrickClassKey> classified_for_;
  // The boxes drawn: a tree over the bricks drawn, rebuilt when they change.
  BrickTreeParams tree_params_;
  TexelStorage texel_storage_ = TexelStorage::native;  // of 8- or 16-bit data (TexelFormat)
  TexelAxes texel_axes_ = kVolumeOrder;  // of the one texture (Slice3dOptions::view_aligned_texture)
  std::optional<std::vector<uint8_t>> tree_drawn_;
  BrickTree tree_;

  // Pre-integration: the table for one sample distance, its source table and texture.
  TransferTable preintegration_source_;
  OpacityPrefix preintegration_prefix_;
  Texture preintegration_texture_;
  std::optional<std::pair<int, double>> preintegrated_for_;  // (transfer generation, distance)
  int preintegration_builds_ = 0;

  // Orthographic frames: the transfer table corrected for one sample distance.
  Texture corrected_texture_;
  Buffer occupancy_buffer_;    // tree_drawn_'s empty reach, for trim_empty_bricks
  Texture occupancy_texture_;  // the buffer as an R8UI buffer texture
  bool occupancy_uploaded_ = false;  // for the current tree
  // trim_cell_size: the cells' value ranges (found on the first frame that
  // trims with them) and, for tree_drawn_, which cells can show something.
  BrickGrid cell_grid_;
  std::vector<BrickRange> cell_ranges_;
  Buffer cell_buffer_;
  Texture cell_texture_;
  bool cells_uploaded_ = false;  // for the current tree
  glm::dvec2 corrected_map_{0.0};
  std::optional<std::pair<int, double>> corrected_for_;  // (transfer generation, distance)

  RenderTarget target_;
  RenderTarget maximum_;              // MIP: the maximum's table coordinate before the transfer function
  Texture depth_;                     // early termination: depth 0 where a pixel is terminated
  Framebuffer composite_framebuffer_; // target_'s colour texture with depth_
  Framebuffer mark_framebuffer_;      // depth_ alone, for the marking pass
  int depth_width_ = 0;
  int depth_height_ = 0;
  QueryPool samples_passed_;
  Buffer sample_counter_;             // RenderParams::count_samples
  Buffer vertex_buffer_;
  GLsizeiptr vertex_buffer_bytes_ = 0;
  std::vector<int64_t> slab_planes_drawn_;  // per lattice slab: planes drawn this frame (FrameStats::slices)
  size_t queries_ = 0;                // GL_SAMPLES_PASSED queries begun this frame
  VertexArray slice_vertices_;
  VertexArray no_vertices_;           // full-screen passes draw from gl_VertexID
  ProgramCache programs_;
};

}  // namespace lamina
