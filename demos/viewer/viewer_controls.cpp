// lamina-viewer's controls: the ImGui panel (rendering, slices, transfer
// function), the slice labels, the help and the progress bar.
#include "viewer.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace lamina {

namespace {

constexpr RenderMode kModes[] = {RenderMode::slice3d, RenderMode::slice2d, RenderMode::splat, RenderMode::shear_warp};

constexpr const char* kSliceNames[] = {"axial", "coronal", "sagittal"};
constexpr const char* kAxisNames = "xyz";

// Work that lasts longer than this shows a progress bar (s).
constexpr double kProgressAfterSeconds = 0.5;

constexpr const char* kShortcuts[][2] = {
    {"left drag (3D)", "orbit"},
    {"middle drag, shift+left drag (3D)", "pan"},
    {"wheel (3D)", "zoom"},
    {"left click/drag (slice)", "move the crosshair"},
    {"right drag (slice)", "window (across) / level (up and down)"},
    {"wheel (slice)", "step the slice"},
    {"drop a file", "open a volume (.json: a transfer function)"},
    {"1 2 3 4", "mode: slice3d, slice2d, splat, shear-warp (CPU)"},
    {"M", "maximum intensity projection"},
    {"L", "shading (lighting)"},
    {"I", "pre-integration"},
    {"[ ]", "fewer / more slices"},
    {"A", "auto classification"},
    {"U", "isosurface on / off (slice3d, slice2d)"},
    {"P", "slice planes in the 3D view"},
    {"B", "background: black, grey, white"},
    {"R", "reset the camera"},
    {"W", "reset window/level"},
    {"S, F12", "screenshot (PNG, path printed)"},
    {"H, F1", "this help"},
    {"Q, Esc", "quit"},
};

}  // namespace

void Viewer::draw_progress(const Layout& layout) {
  std::string what;
  double fraction = 0;
  if (loader_.busy()) {
    const LoadStatus status = loader_.status();
    if (status.seconds < kProgressAfterSeconds) return;
    what = status.phase + " " + (loader_.path().empty() ? std::string("phantom") : loader_.path());
    fraction = status.fraction;
  } else if (refining_) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - refining_since_).count() < kProgressAfterSeconds)
      return;
    what = "uploading the full resolution";
    fraction = upload_fraction_;
  } else {
    return;
  }
  const float s = framebuffer_scale_;
  const Rect& v = layout.view;
  const float width = float(std::max(v.width, 200)) / s;
  ImGui::SetNextWindowPos(ImVec2(float(v.x) / s, float(v.y + v.height) / s), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowSize(ImVec2(width, 0), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("progress", nullptr,
               ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoResize);
  ImGui::TextUnformatted(what.c_str());
  char label[32];
  std::snprintf(label, sizeof label, "%.0f%%", 100 * fraction);
  ImGui::ProgressBar(float(fraction), ImVec2(-1, 0), label);
  ImGui::End();
}

void Viewer::draw_controls(const Layout& layout) {
  const float s = framebuffer_scale_;
  ImGui::SetNextWindowPos(ImVec2(float(layout.controls.x) / s, 0), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(float(layout.controls.width) / s, float(layout.controls.height) / s),
                           ImGuiCond_Always);
  ImGui::Begin("lamina", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::PushItemWidth(-110);

  ImGui::TextWrapped("%s", volume_.source.c_str());
  ImGui::Text("%d x %d x %d %s, values %.6g .. %.6g", volume_.dims.x, volume_.dims.y, volume_.dims.z,
              std::string(to_string(volume_.type)).c_str(), data_range(volume_).min, data_range(volume_).max);
  if (coarse_volume_)
    ImGui::TextDisabled("coarse level 1/%d: %d x %d x %d (dragging, uploading)", coarse_factor_, coarse_volume_->dims.x,
                        coarse_volume_->dims.y, coarse_volume_->dims.z);
  if (!error_.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.35f, 1.0f));
    ImGui::TextWrapped("%s", error_.c_str());
    ImGui::PopStyleColor();
  }
  if (!message_.empty()) ImGui::TextDisabled("%s", message_.c_str());

  draw_rendering_controls();
  draw_surface_controls();
  draw_slice_controls();
  draw_transfer_function_controls();
  ImGui::TextDisabled("H or F1: keyboard and mouse help");
  ImGui::PopItemWidth();
  ImGui::End();
}

void Viewer::draw_rendering_controls() {
  if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::BeginCombo("mode", std::string(to_string(mode_)).c_str())) {
      for (RenderMode m : kModes)
        if (ImGui::Selectable(std::string(to_string(m)).c_str(), m == mode_) && m != mode_) switch_mode(m);
      ImGui::EndCombo();
    }
    if (ImGui::Checkbox("MIP", &params_.mip)) changed();
    ImGui::SameLine();
    if (ImGui::Checkbox("shading", &params_.shading)) changed();
    ImGui::SameLine();
    if (ImGui::Checkbox("pre-integration", &params_.preintegrated)) changed();
    bool sampling_changed = ImGui::RadioButton("2 per voxel", &sampling_, 0);
    ImGui::SameLine();
    sampling_changed |= ImGui::RadioButton("slices", &sampling_, 1);
    ImGui::SameLine();
    sampling_changed |= ImGui::RadioButton("distance", &sampling_, 2);
    if (sampling_changed) {
      params_.slices = 0;
      params_.sample_distance = 0;
      if (sampling_ == 1) params_.slices = stats_.slices > 0 ? stats_.slices : 256;
      if (sampling_ == 2) params_.sample_distance = default_sample_distance(volume_);
      changed();
    }
    if (sampling_ == 1) {
      int slices = int(params_.slices);
      if (ImGui::SliderInt("slice count", &slices, 4, 2048, "%d", ImGuiSliderFlags_Logarithmic)) {
        params_.slices = slices;
        changed();
      }
    } else if (sampling_ == 2) {
      float d = float(params_.sample_distance);
      const float d0 = float(default_sample_distance(volume_));
      if (ImGui::SliderFloat("sample distance", &d, d0 / 8, d0 * 16, "%.4g", ImGuiSliderFlags_Logarithmic)) {
        params_.sample_distance = std::max(double(d), 1e-6);
        changed();
      }
    }
    ImGui::ColorEdit3("background", &background_.x, ImGuiColorEditFlags_NoInputs);
    ImGui::SameLine();
    ImGui::Checkbox("slice planes in 3D", &show_planes_);
    float view[3] = {float(camera_.azimuth), float(camera_.elevation), float(camera_.zoom)};
    if (ImGui::DragFloat3("azim elev zoom", view, 0.2f, 0, 0, "%.4g")) {
      camera_.azimuth = view[0];
      camera_.elevation = std::clamp(double(view[1]), -90.0, 90.0);
      camera_.zoom = std::clamp(double(view[2]), 0.05, 50.0);
      changed();
    }
    if (ImGui::Checkbox("perspective", &camera_.perspective)) changed();
    ImGui::SameLine();
    if (ImGui::Button("reset camera")) reset_camera();

    const int64_t samples = stats_.samples + stats_.samples_skipped;
    std::string level = frame_coarse_ ? " (coarse level 1/" + std::to_string(coarse_factor_) + ")" : "";
    if (!frame_quality_.full()) {
      char reduced[64];
      std::snprintf(reduced, sizeof reduced, " (budget: image 1/%g, samples 1/%g)", frame_quality_.image_divisor,
                    frame_quality_.sample_factor);
      level += reduced;
    }
    ImGui::Text("frame %.1f ms, %lld slices, d %.4g%s", frame_ms_, static_cast<long long>(stats_.slices),
                stats_.sample_distance, level.c_str());
    if (ImGui::Checkbox("count samples (slower)", &params_.count_samples)) changed();
    if (samples > 0)
      ImGui::Text("skipped %.1f%% of %lld samples", 100.0 * double(stats_.samples_skipped) / double(samples),
                  static_cast<long long>(samples));
    else
      ImGui::TextDisabled("skipped: %s", params_.count_samples ? "not counted by this mode" : "not counted");
    ImGui::TextDisabled("%s", context_.gl_renderer().c_str());
  }
}

void Viewer::draw_slice_controls() {
  if (ImGui::CollapsingHeader("Slices", ImGuiTreeNodeFlags_DefaultOpen)) {
    const ValueRange r = data_range(volume_);
    const float speed = float(std::max(r.width(), 1e-9) / 500);
    float window = float(window_level_.window), level = float(window_level_.level);
    if (ImGui::DragFloat("window", &window, speed, float(r.width() * 1e-4), float(2 * r.width()), "%.5g"))
      window_level_.window = std::max(double(window), r.width() * 1e-4);
    if (ImGui::DragFloat("level", &level, speed, float(r.min - r.width()), float(r.max + r.width()), "%.5g"))
      window_level_.level = level;
    ImGui::SameLine();
    if (ImGui::Button("reset")) reset_window_level();
    const glm::ivec3 voxel = glm::clamp(glm::ivec3(crosshair_ * glm::dvec3(volume_.dims)), glm::ivec3(0),
                                        volume_.dims - 1);
    ImGui::Text("crosshair voxel %d, %d, %d: value %.6g", voxel.x, voxel.y, voxel.z,
                data_value(volume_, voxel.x, voxel.y, voxel.z));
  }
}

void Viewer::draw_transfer_function_controls() {
  if (ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
    const std::string shown = tf_source_.empty() ? tf_.name : tf_source_;
    if (ImGui::BeginCombo("preset", shown.c_str())) {
      std::vector<std::string> names = preset_names();
      names.push_back("auto");
      for (const std::string& name : names)
        if (ImGui::Selectable(name.c_str(), name == tf_source_)) apply_transfer_function(name);
      ImGui::EndCombo();
    }
    if (!collection_names_.empty()) {
      // One preset of the last multi-preset file, by name (as --tf FILE:NAME).
      const std::string prefix = collection_path_ + ":";
      const std::string current = tf_source_.starts_with(prefix) ? tf_source_.substr(prefix.size()) : "";
      if (ImGui::BeginCombo("in file", current.c_str())) {
        for (const std::string& name : collection_names_) {
          if (ImGui::Selectable(name.c_str(), name == current)) {
            try {
              apply_transfer_function(prefix + name);
            } catch (const Error& e) {
              error_ = e.what();
            }
          }
        }
        ImGui::EndCombo();
      }
    }
    if (tf_.categorical) ImGui::TextDisabled("categorical: %d labels, each voxel's own", int(tf_.labels.size()));
    TfEditorParams editor;
    editor.width = std::max(100.0f, ImGui::GetContentRegionAvail().x);
    editor.boundaries = boundaries_;
    if (edit_transfer_function(tf_, histogram_, tf_editor_, editor)) {
      tf_source_ = "edited";
      changed();
    }
    ImGui::TextDisabled("click: add, drag: move, right-click: remove");
    ImGui::InputText("file", &tf_path_);
    if (ImGui::Button("save")) {
      try {
        save_transfer_function(tf_path_, tf_);
        message_ = "saved " + tf_path_;
      } catch (const Error& e) {
        error_ = e.what();
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("load")) {
      try {
        apply_transfer_function(tf_path_);
        message_ = "loaded " + tf_path_;
      } catch (const Error& e) {
        error_ = e.what();
      }
    }
    ImGui::SameLine();
    ImGui::TextDisabled("ParaView preset JSON (FILE:NAME picks one of several)");
  }
}

void Viewer::draw_slice_labels(const Layout& layout) {
  if (!has_volume_) return;
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  const float s = framebuffer_scale_;
  for (size_t k = 0; k < 3; ++k) {
    const Rect& r = layout.slices[k];
    if (r.width < 40) continue;
    const int axis = int(kSliceAxes[k]);
    const int index = std::clamp(int(crosshair_[axis] * volume_.dims[axis]), 0, volume_.dims[axis] - 1);
    char text[64];
    std::snprintf(text, sizeof text, "%s %c %d/%d", kSliceNames[k], kAxisNames[axis], index + 1, volume_.dims[axis]);
    const glm::vec3 c = kAxisColors[size_t(axis)];
    const ImVec2 at(float(r.x + 5) / s, float(r.y + 3) / s), size = ImGui::CalcTextSize(text);
    draw->AddRectFilled(ImVec2(at.x - 2, at.y - 1), ImVec2(at.x + size.x + 2, at.y + size.y + 1), IM_COL32(0, 0, 0, 170));
    draw->AddText(at, ImGui::ColorConvertFloat4ToU32(ImVec4(c.x, c.y, c.z, 1)), text);
  }
}

void Viewer::draw_help(const Layout& layout) {
  const float s = framebuffer_scale_;
  ImGui::SetNextWindowPos(ImVec2(float(layout.view.x + 12) / s, float(layout.view.y + 12) / s), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("help", nullptr,
               ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::Text("lamina-viewer: keyboard and mouse");
  ImGui::Separator();
  if (ImGui::BeginTable("shortcuts", 2)) {
    for (const auto& [keys, what] : kShortcuts) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", keys);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(what);
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

}  // namespace lamina
