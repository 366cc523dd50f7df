// lamina render [VOLUME]: one picture (or N timed frames) in any mode.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "common/error.h"
#include "geometry/slicing.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "render/render_session.h"
#include "transfer/transfer_function.h"

namespace lamina::cli {

namespace {

struct RenderOptions {
  std::string volume_path;
  TransferFunctionFlags tf;
  std::string mode = "slice3d";
  int slices = 0;
  double sample_distance = 0;
  CameraParams camera;
  bool shading = false;
  bool mip = false;
  bool preintegrated = false;
  bool no_skip = false;
  bool count_samples = false;
  glm::dvec3 background{0.0};
  std::string framebuffer = "rgba32f";
  std::string out;
  std::string out_float;
  std::string backend = "auto";
  int frames = 1;
  bool json = false;
  int gpu_memory_mb = 0;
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
  add_transfer_function_flags(p, o.tf);
  p.option("mode", &o.mode, "slice3d (default), slice2d, splat or reference");
  p.option("slices", &o.slices, "N planes across the box's extent along the view direction");
  p.option("sample-distance", &o.sample_distance, "distance between planes in world units (default: 2 per voxel)");
  p.option("width", &o.camera.width, "image width in pixels (default 512)");
  p.option("height", &o.camera.height, "image height in pixels (default 512)");
  p.option("azimuth", &o.camera.azimuth, "degrees about +Y (SPEC 4)");
  p.option("elevation", &o.camera.elevation, "degrees about the camera's right axis; positive looks down");
  p.option("zoom", &o.camera.zoom, "zoom factor (default 1: the box's bounding sphere fills the height)");
  p.flag("perspective", &o.camera.perspective, "30-degree perspective instead of orthographic");
  p.flag("shading", &o.shading, "gradient (Blinn-Phong headlight) shading");
  p.flag("mip", &o.mip, "maximum intensity projection");
  p.flag("preintegrated", &o.preintegrated, "pre-integrated transfer function");
  p.flag("no-skip", &o.no_skip, "turn empty-space skipping and early ray termination off");
  p.flag("count-samples", &o.count_samples,
         "slice3d: count the ray samples the shader takes (--json reports them; slows the frame)");
  p.option("background", &o.background, "background R,G,B in [0,1] (default 0,0,0)");
  p.option("framebuffer", &o.framebuffer, "compositing target: rgba32f (default), rgba16f or rgba8");
  p.option("out", &o.out, "PNG to write (default lamina-<volume>.png)");
  p.option("out-float", &o.out_float, "PFM (float RGB of the composited picture) to write");
  p.option("backend", &o.backend, "GL context: egl, osmesa or auto (default: EGL where it works, else OSMesa)");
  p.option("frames", &o.frames, "render N timed frames (default 1)");
  p.option("gpu-memory", &o.gpu_memory_mb,
           "texture memory in MB the volume may take (default: what the GL reports free, on llvmpipe a quarter "
           "of RAM); slice3d pages a volume beyond it");
  p.flag("json", &o.json, "print one JSON line with the settings, GL renderer and frame times");
  add_raw_flags(p, raw);
  add_array_flags(p, array);
  if (!p.parse(args)) return 0;

  const RenderMode mode = parse_render_mode(o.mode, "--mode");
  if (o.camera.width < 1 || o.camera.width > 16384) throw_usage("--width", "expected 1..16384");
  if (o.camera.height < 1 || o.camera.height > 16384) throw_usage("--height", "expected 1..16384");
  if (!(o.camera.zoom > 0)) throw_usage("--zoom", "must be > 0");
  if (o.frames < 1) throw_usage("--frames", "must be >= 1");
  if (o.gpu_memory_mb < 0) throw_usage("--gpu-memory", "must be >= 0");
  if (p.given("slices") && o.slices < 1) throw_usage("--slices", "must be >= 1");
  if (p.given("sample-distance") && !(o.sample_distance > 0)) throw_usage("--sample-distance", "must be > 0");
  if (p.given("slices") && p.given("sample-distance"))
    throw_usage("--slices", "give either --slices or --sample-distance, not both");
  if (o.shading && o.mip) throw_usage("--shading", "cannot be combined with --mip");
  if (o.preintegrated && o.mip) throw_usage("--preintegrated", "cannot be combined with --mip");
  for (int k = 0; k < 3; ++k)
    if (o.background[k] < 0 || o.background[k] > 1) throw_usage("--background", "components must be in [0, 1]");

  RenderParams params;
  params.slices = o.slices;
  params.sample_distance = o.sample_distance;
  params.shading = o.shading;
  params.mip = o.mip;
  params.preintegrated = o.preintegrated;
  params.framebuffer = parse_framebuffer_format(o.framebuffer, "--framebuffer");
  params.skip_empty_space = params.early_termination = !o.no_skip;
  params.count_samples = o.count_samples;
  params.texture_budget_mb = o.gpu_memory_mb;
  const std::optional<Backend> backend = parse_backend(o.backend, "--backend");

  // With no volume at all, the built-in demo scene: the Marschner-Lobb
  // phantom as a shaded iso-surface seen from above the corner, unless a
  // flag says otherwise.
  if (o.volume_path.empty() && !p.given("tf")) {
    o.tf.tf = "iso";
    if (!p.given("azimuth")) o.camera.azimuth = 30;
    if (!p.given("elevation")) o.camera.elevation = 25;
    if (!p.given("mip")) params.shading = true;
  }
  // Long phases (reading, brick ranges, uploading) show a line on a terminal's stderr.
  ProgressLine progress(terminal_progress_params(o.json));
  ReadParams read = read_params(array, raw);
  read.progress = progress.function();
  // Shared with the renderer, which keeps the voxels to fill its pages from.
  const auto shared = std::make_shared<const Volume>(load_volume_argument(o.volume_path, raw_params(p, raw), read));
  const Volume& volume = *shared;
  const TransferFunction tf = resolve_transfer_function_flags(o.tf, volume);

  nlohmann::json report = {{"mode", std::string(to_string(mode))},
                           {"volume", volume.source},
                           {"tf", tf.name},
                           {"width", o.camera.width},
                           {"height", o.camera.height},
                           {"frames", o.frames}};
  FrameParams frame_params;
  frame_params.mode = mode;
  frame_params.camera = o.camera;
  frame_params.render = params;
  frame_params.frames = o.frames;
  frame_params.progress = progress.function();
  Frame frame;
  if (mode == RenderMode::reference) {
    frame = render_reference_frame(volume, tf, frame_params);
    report["backend"] = "cpu";
    report["slices"] = nullptr;
  } else {
    RenderSession session(backend);
    frame = session.render(shared, tf, frame_params);
    const FrameStats& stats = frame.stats;
    report["backend"] = std::string(to_string(session.context().backend()));
    report["gl_renderer"] = session.context().gl_renderer();
    report["gl_version"] = session.context().gl_version();
    report["slices"] = stats.slices;
    report["work"] = {{"polygon_vertices", stats.polygon_vertices}, {"triangles", stats.triangles},
                      {"slab_polygons", stats.slab_polygons},   {"samples", stats.samples},
                      {"draw_calls", stats.draw_calls},         {"bricks_drawn", stats.bricks_drawn},
                      {"bricks_total", stats.bricks_total},     {"fragments_shaded", stats.fragments_shaded},
                      {"samples_skipped", stats.samples_skipped}, {"splats", stats.splats},
                      {"texture_bytes", stats.texture_bytes},   {"pages_resident", stats.pages_resident},
                      {"pages_uploaded", stats.pages_uploaded}, {"page_runs", stats.page_runs}};
  }
  report["mode"] = std::string(to_string(frame.mode));
  report["sample_distance"] = frame.stats.sample_distance;
  const Image& image = frame.image;
  const double covered = covered_fraction(image);
  if (covered == 0)
    std::cerr << "lamina: warning: " << volume.source << ": the image is empty (is the transfer function '" << tf.name
              << "' transparent over the data range " << data_range(volume).min << ".." << data_range(volume).max
              << "?)\n";

  const glm::vec3 background(o.background);
  const std::string out = o.out.empty() ? default_output(o.volume_path) : o.out;
  write_png(out, image, background);
  if (!o.out_float.empty()) write_pfm(o.out_float, image, background);

  report["frame_ms"] = {{"median", frame.frame_ms.median}, {"min", frame.frame_ms.min}, {"max", frame.frame_ms.max}};
  report["out"] = out;
  if (!o.out_float.empty()) report["out_float"] = o.out_float;
  report["covered_fraction"] = covered;
  if (o.json)
    std::cout << report.dump() << "\n";
  else
    std::cout << out << "\n";
  return 0;
}

}  // namespace lamina::cli
