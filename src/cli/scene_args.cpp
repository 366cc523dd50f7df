#include "lamina/cli/scene_args.h"

#include "lamina/common/error.h"

namespace lamina::cli {

void add_view_flags(FlagParser& p, ViewFlags& f) {
  p.option("slices", &f.slices, "N planes across the box's extent along the view direction");
  p.option("sample-distance", &f.sample_distance, "distance between planes in world units (default: 2 per voxel)");
  p.option("azimuth", &f.camera.azimuth, "degrees about +Y (SPEC 4)");
  p.option("elevation", &f.camera.elevation, "degrees about the camera's right axis; positive looks down");
  p.option("zoom", &f.camera.zoom, "zoom factor (default 1: the box's bounding sphere fills the height)");
  p.flag("perspective", &f.camera.perspective, "30-degree perspective instead of orthographic");
  p.flag("shading", &f.shading, "gradient (Blinn-Phong headlight) shading");
  p.flag("mip", &f.mip, "maximum intensity projection");
  p.flag("preintegrated", &f.preintegrated, "pre-integrated transfer function");
  p.option("background", &f.background, "background R,G,B in [0,1] (default 0,0,0)");
}

void check_view_flags(const FlagParser& p, const ViewFlags& f) {
  if (!(f.camera.zoom > 0)) throw_usage("--zoom", "must be > 0");
  if (p.given("slices") && f.slices < 1) throw_usage("--slices", "must be >= 1");
  if (p.given("sample-distance") && !(f.sample_distance > 0)) throw_usage("--sample-distance", "must be > 0");
  if (p.given("slices") && p.given("sample-distance"))
    throw_usage("--slices", "give either --slices or --sample-distance, not both");
  if (f.shading && f.mip) throw_usage("--shading", "cannot be combined with --mip");
  if (f.preintegrated && f.mip) throw_usage("--preintegrated", "cannot be combined with --mip");
  for (int k = 0; k < 3; ++k)
    if (f.background[k] < 0 || f.background[k] > 1) throw_usage("--background", "components must be in [0, 1]");
}

void add_scene_flags(FlagParser& p, SceneFlags& f, const SceneFlagsHelp& help) {
  add_transfer_function_flags(p, f.tf);
  add_view_flags(p, f.view);
  p.option("width", &f.view.camera.width, "image width in pixels (default 512)");
  p.option("height", &f.view.camera.height, "image height in pixels (default 512)");
  p.flag("no-skip", &f.no_skip, "turn empty-space skipping and early ray termination off");
  p.flag("count-samples", &f.count_samples, help.count_samples);
  p.option("out", &f.out, help.out);
  p.option("out-float", &f.out_float, "PFM (float RGB of the composited picture) to write");
  p.option("backend", &f.backend, "GL context: egl, osmesa or auto (default: EGL where it works, else OSMesa)");
  p.flag("no-framebuffer-fetch", &f.no_framebuffer_fetch,
         "early ray termination without GL_EXT_shader_framebuffer_fetch, as a driver without it terminates");
  p.flag("no-software-texels", &f.no_software_texels,
         "keep a software rasteriser's textures as a GPU's: no widening of 8-bit data, no layout along the view");
  p.option("gpu-memory-query", &f.gpu_memory_query,
           "free GPU memory from GL_NVX_gpu_memory_info / GL_ATI_meminfo: driver (default), off, or MB to simulate");
  p.option("volume-filtering", &f.volume_filtering,
           "slice3d's trilinear filtering: probe (default: the driver's GL_LINEAR unless a probe finds it wrong), "
           "driver or shader");
  p.flag("json", &f.json, help.json);
}

void check_scene_flags(const FlagParser& p, const SceneFlags& f) {
  const CameraParams& c = f.view.camera;
  if (c.width < 1 || c.width > 16384) throw_usage("--width", "expected 1..16384");
  if (c.height < 1 || c.height > 16384) throw_usage("--height", "expected 1..16384");
  check_view_flags(p, f.view);
  scene_gl_paths(f);
}

GlPaths scene_gl_paths(const SceneFlags& f) {
  GlPaths paths;
  paths.framebuffer_fetch = !f.no_framebuffer_fetch;
  paths.software_texels = !f.no_software_texels;
  parse_gpu_memory_query(f.gpu_memory_query, "--gpu-memory-query", paths);
  paths.volume_filtering = parse_volume_filtering(f.volume_filtering, "--volume-filtering");
  return paths;
}

RenderParams scene_render_params(const SceneFlags& f) {
  RenderParams params;
  params.slices = f.view.slices;
  params.sample_distance = f.view.sample_distance;
  params.shading = f.view.shading;
  params.mip = f.view.mip;
  params.preintegrated = f.view.preintegrated;
  params.skip_empty_space = params.early_termination = !f.no_skip;
  params.count_samples = f.count_samples;
  return params;
}

}  // namespace lamina::cli
