// lamina render [VOLUME]: one picture (or N timed frames) in any mode.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "lamina/cli/commands.h"
#include "lamina/cli/progress_line.h"
#include "lamina/cli/scene_args.h"
#include "lamina/common/error.h"
#include "lamina/geometry/slicing.h"
#include "lamina/image/image.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/coarse_level.h"
#include "lamina/paging/page_fill.h"
#include "lamina/reference/reference.h"
#include "lamina/render/renderer.h"
#include "lamina/render/render_session.h"
#include "lamina/render/slice3d/options.h"
#include "lamina/transfer/surface_style.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/chunked_volume.h"

namespace lamina::cli {

namespace {

struct RenderOptions {
  std::string volume_path;
  SceneFlags scene;
  std::string mode = "slice3d";
  std::string framebuffer = "rgba32f";
  int frames = 1;
  int gpu_memory_mb = 0;
  int memory_mb = 0;
  std::string ray_end;
  std::string iso;
  glm::dvec3 iso_color = SurfaceStyle{}.color;
};

std::string default_output(const std::string& volume_path) {
  if (volume_path.empty()) return "lamina-phantom.png";
  std::string stem = std::filesystem::path(volume_path).filename().string();
  for (const char* ext : {".gz", ".nii", ".nrrd", ".nhdr", ".vti", ".raw"})
    if (stem.size() > std::strlen(ext) && stem.ends_with(ext)) stem.resize(stem.size() - std::strlen(ext));
  return "lamina-" + stem + ".png";
}

}  // namespace

int render_command(const std::vector<std::string>& args) {
  RenderOptions o;
  RawFlags raw;
  ArrayFlags array;
  FlagParser p("lamina render");
  p.positional("VOLUME", &o.volume_path, false,
               "volume file (.nrrd .nhdr .nii .nii.gz .vti, or raw with --raw-*) or phantom:NAME; "
               "default: the demo scene (the Marschner-Lobb phantom, tf iso, shaded, azimuth 30, elevation 25)");
  add_scene_flags(p, o.scene,
                  {.out = "PNG to write (default lamina-<volume>.png)",
                   .count_samples = "slice3d: count the ray samples the shader takes (--json reports them; slows the frame)",
                   .json = "print one JSON line with the settings, GL renderer and frame times"});
  p.option("mode", &o.mode,
           "slice3d (default), slice2d, splat, reference or shear-warp (CPU); surface: the --iso surface alone");
  p.option("iso", &o.iso,
           "isosurface(s) at these data values, comma-separated: opaque, shaded by the headlight, inside the "
           "volume (slice3d, slice2d, reference) or alone (--mode surface); docs/isosurfaces.md");
  p.option("iso-color", &o.iso_color, "the isosurface's colour R,G,B in [0,1] (default 0.93,0.88,0.78)");
  p.option("framebuffer", &o.framebuffer, "compositing target: rgba32f (default), rgba16f or rgba8");
  p.option("frames", &o.frames, "render N timed frames (default 1)");
  p.option("gpu-memory", &o.gpu_memory_mb,
           "texture memory in MB the volume may take (default: what the GL reports free, on llvmpipe a quarter "
           "of RAM); slice3d pages a volume beyond it");
  p.option("memory", &o.memory_mb,
           "host memory in MB lamina may take (default: no limit); files are mapped or decoded once into the "
           "cache and their pages released as they are read (docs/large-volumes.md)");
  p.option("ray-end", &o.ray_end,
           "reference: a .pfm of the image's size whose first channel is the depth, along the view from the eye in "
           "world units, where each pixel's ray ends (an opaque surface; inf: none)");
  add_raw_flags(p, raw);
  add_array_flags(p, array);
  if (!p.parse(args)) return 0;

  // --mode surface: slice3d's GL path drawing the surface alone.
  const bool surface_alone = o.mode == "surface";
  const RenderMode mode = surface_alone ? RenderMode::slice3d : parse_render_mode(o.mode, "--mode");
  SurfaceStyle surface;
  if (p.given("iso")) surface.isovalues = parse_number_list("--iso", o.iso);
  surface.color = o.iso_color;
  surface.volume = !surface_alone;
  if (surface_alone && !surface.drawn()) throw_usage("--mode", "surface needs --iso V");
  check_scene_flags(p, o.scene);
  if (o.frames < 1) throw_usage("--frames", "must be >= 1");
  if (o.gpu_memory_mb < 0) throw_usage("--gpu-memory", "must be >= 0");
  if (o.memory_mb < 0) throw_usage("--memory", "must be >= 0");
  if (!o.ray_end.empty() && mode != RenderMode::reference) throw_usage("--ray-end", "is for --mode reference");

  SceneFlags& scene = o.scene;
  RenderParams params = scene_render_params(scene);
  params.framebuffer = parse_framebuffer_format(o.framebuffer, "--framebuffer");
  params.texture_budget_mb = o.gpu_memory_mb;
  params.host_memory_mb = o.memory_mb;
  const std::optional<Backend> backend = parse_backend(scene.backend, "--backend");

  // With no volume at all, the built-in demo scene: the Marschner-Lobb
  // phantom as a shaded iso-surface seen from above the corner, unless a
  // flag says otherwise.
  if (o.volume_path.empty() && !p.given("tf")) {
    scene.tf.tf = "iso";
    if (!p.given("azimuth")) scene.view.camera.azimuth = 30;
    if (!p.given("elevation")) scene.view.camera.elevation = 25;
    if (!p.given("mip")) params.shading = true;
  }
  // Long phases (reading, brick ranges, uploading) show a line on a terminal's stderr.
  ProgressLine progress(terminal_progress_params(scene.json));
  ReadParams read = read_params(array, raw);
  read.progress = progress.function();
  // Shared with the renderer, which keeps the voxels to fill its pages from.
  read.memory_mb = o.memory_mb;
  // A chunked file the frame pages (beyond the texture budget or --memory)
  // stays in its chunks: the page fills read the chunks they overlap.
  if (mode == RenderMode::slice3d) {
    read.chunked_reading = ReadParams::ChunkedReading::when_large;
    read.chunked_page_bytes = uint64_t(texture_budget_bytes(
        {.requested_mb = o.gpu_memory_mb, .physical_bytes = physical_memory_bytes(), .host_memory_mb = o.memory_mb}));
  }
  const std::optional<RawParams> raw_given = raw_params(p, raw);
  // A far view, whose pixel covers more than a voxel, reads the coarsest
  // level of the file's pyramid whose voxel is still no larger than a pixel.
  int pyramid_level = 0;
  if (!o.volume_path.empty() && !raw_given && !p.given("level") && is_chunked_path(o.volume_path) &&
      pyramid_levels(o.volume_path) > 1) {
    const Volume geometry = volume_geometry(open_chunked_volume(o.volume_path, read)->geometry());
    pyramid_level = pyramid_level_for_spacing(o.volume_path, read,
                                              pixel_footprint(make_volume_camera(geometry, scene.view.camera)));
    read.level = pyramid_level;
  }
  // A chunked file left in its chunks is opened without a pass; the exact
  // stored range comes from the one pass that finds slice3d's brick ranges.
  const bool chunked_file = mode == RenderMode::slice3d && !raw_given && is_chunked_path(o.volume_path);
  if (chunked_file) read.find_stored_range = false;
  Volume loaded = load_volume_argument(o.volume_path, raw_given, read);
  if (chunked_file)
    finish_stored_range(loaded, make_brick_grid(loaded.dims, loaded.spacing, Slice3dOptions{}.brick_size), read.progress);
  const auto shared = std::make_shared<const Volume>(std::move(loaded));
  const Volume& volume = *shared;
  const TransferFunction tf = resolve_transfer_function_flags(scene.tf, volume);

  nlohmann::json report = {{"mode", std::string(to_string(mode))},
                           {"volume", volume.source},
                           {"tf", tf.name},
                           {"width", scene.view.camera.width},
                           {"height", scene.view.camera.height},
                           {"frames", o.frames}};
  FrameParams frame_params;
  frame_params.mode = mode;
  frame_params.camera = scene.view.camera;
  frame_params.render = params;
  frame_params.frames = o.frames;
  frame_params.progress = progress.function();
  if (!o.ray_end.empty()) {
    const Image depths = read_pfm(o.ray_end);
    if (depths.width != scene.view.camera.width || depths.height != scene.view.camera.height)
      throw_bad_input(o.ray_end, "is " + std::to_string(depths.width) + "x" + std::to_string(depths.height) +
                                     ", the image " + std::to_string(scene.view.camera.width) + "x" +
                                     std::to_string(scene.view.camera.height));
    for (const glm::vec4& depth : depths.pixels) frame_params.ray_end.push_back(depth.x);
  }
  frame_params.surface = surface;
  Frame frame;
  if (mode == RenderMode::reference) {
    check_host_memory(host_memory_needs(mode, volume, params, false, 0));
    frame = render_reference_frame(volume, tf, frame_params);
    report["backend"] = "cpu";
    report["slices"] = nullptr;
  } else if (mode == RenderMode::shear_warp) {
    frame = render_shear_warp_frame(shared, tf, frame_params);
    report["backend"] = "cpu";
    report["slices"] = frame.stats.slices;
    report["work"] = {{"samples", frame.stats.samples}};
  } else {
    RenderSession session(backend, scene_gl_paths(scene));
    frame = session.render(shared, tf, frame_params);
    const FrameStats& stats = frame.stats;
    report["backend"] = std::string(to_string(session.context().backend()));
    report["gl_renderer"] = session.context().gl_renderer();
    report["gl_version"] = session.context().gl_version();
    const Capabilities& caps = session.context().capabilities();
    const GlPaths& paths = session.context().paths();
    report["gl_paths"] = {{"framebuffer_fetch", caps.framebuffer_fetch},
                          {"software_texels", caps.software_rasteriser && paths.software_texels},
                          {"gpu_memory_query", scene.gpu_memory_query}};
    // slice3d's choice, made (and probed) when its renderer was (not for a surface alone).
    if (mode == RenderMode::slice3d && surface.volume)
      report["gl_paths"]["volume_filtering"] = session.context().shader_filtering() ? "shader" : "driver";
    report["slices"] = stats.slices;
    report["work"] = {{"polygon_vertices", stats.polygon_vertices}, {"triangles", stats.triangles},
                      {"slab_polygons", stats.slab_polygons},   {"samples", stats.samples},
                      {"draw_calls", stats.draw_calls},         {"bricks_drawn", stats.bricks_drawn},
                      {"bricks_total", stats.bricks_total},     {"fragments_shaded", stats.fragments_shaded},
                      {"samples_skipped", stats.samples_skipped}, {"splats", stats.splats},
                      {"texture_bytes", stats.texture_bytes},   {"pages_resident", stats.pages_resident},
                      {"pages_uploaded", stats.pages_uploaded}, {"page_runs", stats.page_runs}};
  }
  report["mode"] = surface_alone ? std::string("surface") : std::string(to_string(frame.mode));
  if (surface.drawn()) {
    report["iso"] = surface.isovalues;
    if (frame.mode != RenderMode::reference)
      report["surface"] = {{"vertices", frame.surface_vertices},
                           {"triangles", frame.surface_triangles},
                           {"extract_ms", frame.extract_ms}};
  }
  report["sample_distance"] = frame.stats.sample_distance;
  const Image& image = frame.image;
  const double covered = covered_fraction(image);
  if (covered == 0 && !surface.drawn())
    std::cerr << "lamina: warning: " << volume.source << ": the image is empty (is the transfer function '" << tf.name
              << "' transparent over the data range " << data_range(volume).min << ".." << data_range(volume).max
              << "?)\n";

  const glm::vec3 background(scene.view.background);
  const std::string out = scene.out.empty() ? default_output(o.volume_path) : scene.out;
  write_png(out, image, background);
  if (!scene.out_float.empty()) write_pfm(scene.out_float, image, background);

  report["frame_ms"] = {{"median", frame.frame_ms.median}, {"min", frame.frame_ms.min}, {"max", frame.frame_ms.max}};
  report["out"] = out;
  if (!scene.out_float.empty()) report["out_float"] = scene.out_float;
  report["covered_fraction"] = covered;
  if (is_chunked_path(o.volume_path)) report["level"] = read.level;
  if (volume.chunks) {
    const ChunkStats chunks = volume.chunks->stats();
    report["chunks"] = {{"count", volume.chunks->chunk_count()},       {"decoded", chunks.chunks_decoded},
                        {"cache_hits", chunks.cache_hits},             {"bytes_read", chunks.bytes_read},
                        {"peak_decoded_bytes", chunks.peak_decoded_bytes}, {"cache_bytes", volume.chunks->cache_capacity()}};
  }
  if (scene.json)
    std::cout << report.dump() << "\n";
  else
    std::cout << out << "\n";
  return 0;
}

}  // namespace lamina::cli
