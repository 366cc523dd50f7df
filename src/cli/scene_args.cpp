#include "cli/scene_args.h"

#include "common/error.h"

namespace lamina::cli {

void add_scene_flags(FlagParser& p, SceneFlags& f, const SceneFlagsHelp& help) {
  add_transfer_function_flags(p, f.tf);
  p.option("slices", &f.slices, "N planes across the box's extent along the view direction");
  p.option("sample-distance", &f.sample_distance, "distance between planes in world units (default: 2 per voxel)");
  p.option("width", &f.camera.width, "image width in pixels (default 512)");
  p.option("height", &f.camera.height, "image height in pixels (default 512)");
  p.option("azimuth", &f.camera.azimuth, "degrees about +Y (SPEC 4)");
  p.option("elevation", &f.camera.elevation, "degrees about the camera's right axis; positive looks down");
  p.option("zoom", &f.camera.zoom, "zoom factor (default 1: the box's bounding sphere fills the height)");
  p.flag("perspective", &f.camera.perspective, "30-degree perspective instead of orthographic");
  p.flag("shading", &f.shading, "gradient (Blinn-Phong headlight) shading");
  p.flag("mip", &f.mip, "maximum intensity projection");
  p.flag("preintegrated", &f.preintegrated, "pre-integrated transfer function");
  p.flag("no-skip", &f.no_skip, "turn empty-space skipping and early ray termination off");
  p.flag("count-samples", &f.count_samples, help.count_samples);
  p.option("background", &f.background, "background R,G,B in [0,1] (default 0,0,0)");
  p.option("out", &f.out, help.out);
  p.option("out-float", &f.out_float, "PFM (float RGB of the composited picture) to write");
  p.option("backend", &f.backend, "GL context: egl, osmesa or auto (default: EGL where it works, else OSMesa)");
  p.flag("json", &f.json, help.json);
}

void check_scene_flags(const FlagParser& p, const SceneFlags& f) {
  if (f.camera.width < 1 || f.camera.width > 16384) throw_usage("--width", "expected 1..16384");
  if (f.camera.height < 1 || f.camera.height > 16384) throw_usage("--height", "expected 1..16384");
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

RenderParams scene_render_params(const SceneFlags& f) {
  RenderParams params;
  params.slices = f.slices;
  params.sample_distance = f.sample_distance;
  params.shading = f.shading;
  params.mip = f.mip;
  params.preintegrated = f.preintegrated;
  params.skip_empty_space = params.early_termination = !f.no_skip;
  params.count_samples = f.count_samples;
  return params;
}

}  // namespace lamina::cli
