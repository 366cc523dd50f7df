// lamina-viewer's isosurface: the isovalue slider, the surface toggle and
// the export, with the extraction on a worker thread (surface_worker.h) and
// the mesh drawn in slice3d and slice2d frames (render/surface_renderer.h).
#include <imgui.h>
#include <imgui_stdlib.h>

#include "lamina/surface/mesh_io.h"
#include "viewer.h"

namespace lamina {

namespace {

bool surface_drawn_in(RenderMode mode) { return mode == RenderMode::slice3d || mode == RenderMode::slice2d; }

}  // namespace

bool Viewer::surface_pending() const {
  return show_surface_ && (surface_worker_.busy() || !surface_mesh_ || surface_isovalue_ != surface_style_.isovalues[0]);
}

void Viewer::request_surface() {
  if (show_surface_ && has_volume_) surface_worker_.request(surface_style_.isovalues[0]);
}

// A finished extraction replaces the mesh drawn; one for an isovalue the
// slider has left is shown too (the next one follows).
void Viewer::poll_surface() {
  std::optional<ExtractedSurface> done = surface_worker_.take();
  if (!done) return;
  if (!done->mesh) {
    error_ = "isosurface: " + done->error;
    return;
  }
  context_.make_current();
  if (!surface_renderer_) {
    surface_renderer_ = std::make_unique<SurfaceRenderer>(context_);
    surface_renderer_->set_volume(volume_);
  }
  surface_renderer_->set_mesh(*done->mesh);
  surface_mesh_ = std::move(done->mesh);
  surface_isovalue_ = done->isovalue;
  extract_ms_ = done->ms;
  changed();
}

// slice3d and slice2d end their rays at the surface; MIP has no place for an opaque surface.
bool Viewer::draws_surface() const {
  return show_surface_ && surface_renderer_ && surface_mesh_ && surface_drawn_in(mode_) && !params_.mip;
}

void Viewer::draw_surface_controls() {
  if (!ImGui::CollapsingHeader("Isosurface", ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (ImGui::Checkbox("surface", &show_surface_)) {
    request_surface();
    changed();
  }
  ImGui::SameLine();
  float color[3] = {float(surface_style_.color.x), float(surface_style_.color.y), float(surface_style_.color.z)};
  if (ImGui::ColorEdit3("colour", color, ImGuiColorEditFlags_NoInputs)) {
    surface_style_.color = glm::dvec3(color[0], color[1], color[2]);
    changed();
  }
  const ValueRange r = data_range(volume_);
  float iso = float(surface_style_.isovalues[0]);
  if (ImGui::SliderFloat("isovalue", &iso, float(r.min), float(r.max), "%.5g")) {
    surface_style_.isovalues[0] = std::clamp(double(iso), r.min, r.max);
    if (!show_surface_) show_surface_ = true;
    request_surface();
  }
  if (show_surface_ && !surface_drawn_in(mode_))
    ImGui::TextDisabled("drawn in slice3d and slice2d (modes 1, 2)");
  else if (show_surface_ && params_.mip)
    ImGui::TextDisabled("not drawn with MIP");
  if (surface_worker_.busy())
    ImGui::TextDisabled("extracting at %.5g ...", surface_style_.isovalues[0]);
  else if (surface_mesh_)
    ImGui::Text("%lld triangles at %.5g, extracted in %.0f ms", static_cast<long long>(surface_mesh_->triangles.size()),
                surface_isovalue_, extract_ms_);
  ImGui::InputText("mesh file", &mesh_path_);
  ImGui::SameLine();
  if (ImGui::Button("export")) export_surface();
  ImGui::TextDisabled(".ply .stl .obj or .glb: the surface at the isovalue shown");
}

void Viewer::export_surface() {
  try {
    if (!surface_mesh_) throw_usage("export", "no isosurface yet: tick 'surface' or move the isovalue slider");
    mesh_format_of(mesh_path_, "mesh file");
    write_mesh(mesh_path_, *surface_mesh_);
    message_ = "exported " + mesh_path_;
    error_.clear();
  } catch (const Error& e) {
    error_ = e.what();
  }
}

}  // namespace lamina
