// The flags that describe one rendered picture, shared by `lamina render`
// and `lamina-mpi render`: the camera, the sampling, the mode, skipping, the
// transfer function and the outputs, with their checks.
#pragma once

#include <string>

#include "lamina/cli/args.h"
#include "lamina/cli/commands.h"
#include "lamina/geometry/camera.h"
#include "lamina/gl/context.h"
#include "lamina/render/renderer.h"

namespace lamina::cli {

// The view and its sampling, which the viewer takes too: the camera's
// angles, zoom and projection (its image size is each command's own, with
// its own default and limits), the planes, the mode and the background.
struct ViewFlags {
  CameraParams camera;
  int slices = 0;
  double sample_distance = 0;
  bool shading = false;
  bool mip = false;
  bool preintegrated = false;
  glm::dvec3 background{0.0};
};

void add_view_flags(FlagParser& parser, ViewFlags& flags);
// After parsing: usage errors naming the flag.
void check_view_flags(const FlagParser& parser, const ViewFlags& flags);

struct SceneFlags {
  TransferFunctionFlags tf;
  ViewFlags view;
  bool no_skip = false;
  bool count_samples = false;
  std::string out;
  std::string out_float;
  std::string backend = "auto";
  // The optional GL paths forced off or simulated (gl/context.h, GlPaths).
  bool no_framebuffer_fetch = false;
  bool no_software_texels = false;
  std::string gpu_memory_query = "driver";
  std::string volume_filtering = "probe";
  bool json = false;
};

// What differs between the commands' help texts.
struct SceneFlagsHelp {
  std::string out = "PNG to write";
  std::string count_samples = "count the ray samples the shader takes (--json reports them; slows the frame)";
  std::string json = "print one JSON line with the settings and the frame's figures";
};

void add_scene_flags(FlagParser& parser, SceneFlags& flags, const SceneFlagsHelp& help = {});
// After parsing: usage errors naming the flag for values out of range and
// combinations that do not go together.
void check_scene_flags(const FlagParser& parser, const SceneFlags& flags);
// The render parameters the flags give (--no-skip: neither skipping nor
// early termination).
RenderParams scene_render_params(const SceneFlags& flags);
// The GL paths the flags allow (throws a usage error for a bad --gpu-memory-query).
GlPaths scene_gl_paths(const SceneFlags& flags);

}  // namespace lamina::cli
