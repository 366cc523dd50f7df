// lamina-viewer [VOLUME]: the interactive slice viewer (viewer.h).
//
// With --screenshot OUT.png it renders --frames N frames (default 3), writes
// the window to OUT.png and exits: the 3D view is the top-left
// --width x --height region of the screenshot (layout.h).
#include <exception>
#include <iostream>

#include "lamina/cli/commands.h"
#include "lamina/cli/scene_args.h"
#include "lamina/common/error.h"
#include "lamina/common/quote.h"
#include "lamina/gl/shaders.h"
#include "viewer.h"

namespace {

lamina::ViewerOptions parse_options(const std::vector<std::string>& args, bool& run) {
  using namespace lamina;
  ViewerOptions o;
  std::string mode = "slice3d";
  cli::ViewFlags view;
  view.camera = o.camera;
  bool no_planes = false;
  cli::RawFlags raw;
  cli::ArrayFlags array;
  cli::FlagParser p("lamina-viewer");
  p.positional("VOLUME", &o.volume_path, false,
               "volume file (.nrrd .nhdr .nii .nii.gz .vti .pvti .vtk, or raw with --raw-*) or phantom:NAME; "
               "default: the built-in Marschner-Lobb phantom");
  cli::TransferFunctionFlags tf;
  cli::add_transfer_function_flags(p, tf);
  p.option("mode", &mode, "slice3d (default), slice2d, splat or shear-warp");
  cli::add_view_flags(p, view);
  p.option("width", &view.camera.width, "3D view width in pixels (default 720)");
  p.option("height", &view.camera.height, "3D view height in pixels (default 720)");
  p.flag("no-planes", &no_planes, "do not draw the slice planes in the 3D view");
  p.flag("help-overlay", &o.show_help, "start with the keyboard help shown");
  p.option("screenshot", &o.screenshot, "write the window to this PNG after --frames frames and exit");
  p.option("frames", &o.frames, "render N frames, then exit (default with --screenshot: 3)");
  std::string coarse = "auto";
  p.option("coarse", &coarse,
           "slice3d's coarse level, drawn while dragging and uploading: auto (volumes above 256^3, by size), off, "
           "or a factor 2, 4, 8 or 16");
  p.option("drag", &o.drag_degrees,
           "scripted frames (--frames) orbit by this many degrees each, as a drag does, under the interaction "
           "budget; the last line reports their frame times");
  std::string iso;
  p.option("iso", &iso, "start with the isosurface at this data value shown (slice3d, slice2d; the slider moves it)");
  p.option("iso-color", &o.iso_color, "the isosurface's colour R,G,B in [0,1] (default 0.93,0.88,0.78)");
  p.flag("show-coarse", &o.show_coarse, "scripted frames (--frames) show the coarse level, not the full resolution");
  cli::add_raw_flags(p, raw);
  cli::add_array_flags(p, array);
  run = p.parse(args);
  if (!run) return o;

  o.mode = parse_render_mode(mode, "--mode");
  if (p.given("iso")) o.iso = cli::parse_double("--iso", iso);
  for (int c = 0; c < 3; ++c)
    if (!(o.iso_color[c] >= 0 && o.iso_color[c] <= 1)) throw_usage("--iso-color", "expected R,G,B in 0..1");
  if (coarse == "auto") o.coarse = 0;
  else if (coarse == "off") o.coarse = 1;
  else if (coarse == "2" || coarse == "4" || coarse == "8" || coarse == "16") o.coarse = std::stoi(coarse);
  else throw_usage("--coarse", "expected auto, off, 2, 4, 8 or 16, got " + quote(coarse));
  if (o.show_coarse && o.coarse == 1) throw_usage("--show-coarse", "needs a coarse level (not --coarse off)");
  if (o.mode == RenderMode::reference) throw_usage("--mode", "the viewer shows slice3d, slice2d, splat or shear-warp");
  if (view.camera.width < 16 || view.camera.width > 8192) throw_usage("--width", "expected 16..8192");
  if (view.camera.height < 48 || view.camera.height > 8192) throw_usage("--height", "expected 48..8192");
  cli::check_view_flags(p, view);
  if (p.given("frames") && o.frames < 1) throw_usage("--frames", "must be >= 1");
  if (!o.screenshot.empty() && o.frames == 0) o.frames = 3;
  o.camera = view.camera;
  o.render.slices = view.slices;
  o.render.sample_distance = view.sample_distance;
  o.render.shading = view.shading;
  o.render.mip = view.mip;
  o.render.preintegrated = view.preintegrated;
  o.background = glm::vec3(view.background);
  o.show_planes = !no_planes;
  o.raw = cli::raw_params(p, raw);
  o.read = cli::read_params(array, raw);
  o.tf = tf.tf;
  o.placement.absolute = tf.absolute;
  o.placement.opacity = resolve_opacity(tf.opacity, "--opacity");
  return o;
}

}  // namespace

namespace lamina {
const EmbeddedShader* viewer_shaders();  // demos/viewer/shaders/*.glsl, embedded by CMake
}

int main(int argc, char** argv) {
  lamina::register_shaders(lamina::viewer_shaders());
  try {
    bool run = true;
    const lamina::ViewerOptions options = parse_options(std::vector<std::string>(argv + 1, argv + argc), run);
    if (!run) return 0;
    lamina::Viewer viewer(options);
    return viewer.run();
  } catch (const lamina::Error& e) {
    std::cerr << "lamina-viewer: " << e.what() << "\n";
    return int(e.kind);
  } catch (const std::bad_alloc&) {
    std::cerr << "lamina-viewer: out of memory\n";
    return int(lamina::ErrorKind::bad_input);
  } catch (const std::exception& e) {
    std::cerr << "lamina-viewer: " << e.what() << "\n";
    return int(lamina::ErrorKind::bad_input);
  }
}
