#include "tf_editor.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lamina {

namespace {

constexpr float kPickRadius = 7;   // pixels within which a click takes a point
constexpr float kBarHeight = 18;
constexpr float kMarkerHeight = 10;

ImU32 to_color(const glm::dvec3& rgb, float alpha = 1) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(float(rgb.x), float(rgb.y), float(rgb.z), alpha));
}

// Maps data values to the canvas's x and back.
struct Axis {
  double min = 0, max = 1;
  float left = 0, width = 1;
  float to_x(double value) const { return left + float((value - min) / (max - min)) * width; }
  double to_value(float x) const { return min + double((x - left) / width) * (max - min); }
};

// The data values the editor spans: the histogram's and every point's.
Axis make_axis(const TransferFunction& tf, const Histogram& histogram, float left, float width) {
  const ValueRange tf_range = defined_range(tf);
  Axis axis{std::min(histogram.range.min, tf_range.min), std::max(histogram.range.max, tf_range.max), left, width};
  if (!(axis.max > axis.min)) axis.max = axis.min + 1;
  return axis;
}

// Index of the point nearest `mouse_x` (and `mouse_y` where the points have a
// height) within the pick radius, or -1.
template <class Points, class Position>
int pick(const Points& points, Position position, ImVec2 mouse) {
  int best = -1;
  float best_distance = kPickRadius;
  for (size_t i = 0; i < points.size(); ++i) {
    const ImVec2 p = position(points[i]);
    const float d = std::hypot(p.x - mouse.x, p.y - mouse.y);
    if (d <= best_distance) {
      best_distance = d;
      best = int(i);
    }
  }
  return best;
}

// x clamped strictly between the neighbours of point `i`, so the list stays sorted.
template <class Points>
double clamp_between_neighbours(const Points& points, int i, double x, const Axis& axis) {
  const double gap = 1e-6 * (axis.max - axis.min);
  const double lo = i > 0 ? points[size_t(i) - 1].x + gap : axis.min;
  const double hi = i + 1 < int(points.size()) ? points[size_t(i) + 1].x - gap : axis.max;
  return std::clamp(x, lo, std::max(lo, hi));
}

template <class Points, class Point>
int insert_sorted(Points& points, const Point& point) {
  const auto at = std::upper_bound(points.begin(), points.end(), point.x,
                                   [](double x, const Point& p) { return x < p.x; });
  return int(points.insert(at, point) - points.begin());
}

// The colour shown at a value: a categorical function's nearest label (its
// own colour applies only at the label value itself), else c(x).
glm::dvec3 shown_color(const TransferFunction& tf, double value) {
  if (!tf.categorical || tf.labels.empty()) return color_at(tf, value);
  const auto it = std::lower_bound(tf.labels.begin(), tf.labels.end(), value,
                                   [](const Label& l, double x) { return l.value < x; });
  if (it == tf.labels.begin()) return it->rgb;
  if (it == tf.labels.end()) return tf.labels.back().rgb;
  return value - std::prev(it)->value < it->value - value ? std::prev(it)->rgb : it->rgb;
}

void draw_histogram(ImDrawList* draw, const Histogram& histogram, const Axis& axis, float top, float height) {
  if (histogram.counts.empty()) return;
  const uint64_t peak = *std::max_element(histogram.counts.begin(), histogram.counts.end());
  const double log_peak = std::log1p(double(peak));
  if (log_peak <= 0) return;
  const double bin_width = histogram.bin_width();
  // One bar per pixel column: the largest bin the column covers.
  for (int column = 0; column < int(axis.width); ++column) {
    const double v0 = axis.to_value(axis.left + float(column)), v1 = axis.to_value(axis.left + float(column + 1));
    const double b0 = (v0 - histogram.range.min) / bin_width, b1 = (v1 - histogram.range.min) / bin_width;
    if (b1 <= 0 || b0 >= double(histogram.counts.size())) continue;
    const size_t first = size_t(std::max(0.0, std::floor(b0)));
    const size_t last = std::min(histogram.counts.size() - 1, size_t(std::max(0.0, std::ceil(b1) - 1)));
    uint64_t count = 0;
    for (size_t b = first; b <= last; ++b) count = std::max(count, histogram.counts[b]);
    const float h = float(std::log1p(double(count)) / log_peak) * height;
    const float x = axis.left + float(column);
    draw->AddRectFilled(ImVec2(x, top + height - h), ImVec2(x + 1, top + height), IM_COL32(255, 255, 255, 70));
  }
}

}  // namespace

bool edit_transfer_function(TransferFunction& tf, const Histogram& histogram, TfEditorState& state,
                            const TfEditorParams& params) {
  bool changed = false;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float curve_top = origin.y, curve_height = params.curve_height;
  const float bar_top = curve_top + curve_height + 4;
  const float marker_top = bar_top + kBarHeight;
  const ImVec2 size(params.width, marker_top + kMarkerHeight - origin.y);
  ImGui::InvisibleButton("##transfer_function", size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  const Axis axis = make_axis(tf, histogram, origin.x, params.width);
  const auto alpha_y = [&](double alpha) { return curve_top + float(1.0 - alpha) * curve_height; };
  const auto opacity_position = [&](const OpacityPoint& p) { return ImVec2(axis.to_x(p.x), alpha_y(p.alpha)); };
  const bool in_curve = mouse.y < bar_top;

  // Mouse: press takes or adds a point, drag moves it, right-click removes it.
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    const double value = std::clamp(axis.to_value(mouse.x), axis.min, axis.max);
    if (in_curve) {
      state.dragged_opacity = pick(tf.opacities, opacity_position, mouse);
      if (state.dragged_opacity < 0) {
        const double alpha = std::clamp(1.0 - double((mouse.y - curve_top) / curve_height), 0.0, 1.0);
        state.dragged_opacity = insert_sorted(tf.opacities, OpacityPoint{value, alpha});
        changed = true;
      }
    } else if (tf.categorical) {
      // Labels are the volume's values: pick one to recolour, never move or add.
      state.selected_color = pick(tf.labels, [&](const Label& l) { return ImVec2(axis.to_x(l.value), mouse.y); }, mouse);
    } else {
      state.dragged_color = pick(tf.colors, [&](const ColorPoint& p) { return ImVec2(axis.to_x(p.x), mouse.y); }, mouse);
      if (state.dragged_color < 0) {
        state.dragged_color = insert_sorted(tf.colors, ColorPoint{value, color_at(tf, value)});
        changed = true;
      }
      state.selected_color = state.dragged_color;
    }
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
    if (in_curve) {
      const int i = pick(tf.opacities, opacity_position, mouse);
      if (i >= 0 && tf.opacities.size() > 1) {
        tf.opacities.erase(tf.opacities.begin() + i);
        changed = true;
      }
    } else if (!tf.categorical) {
      const int i = pick(tf.colors, [&](const ColorPoint& p) { return ImVec2(axis.to_x(p.x), mouse.y); }, mouse);
      if (i >= 0 && tf.colors.size() > 1) {
        tf.colors.erase(tf.colors.begin() + i);
        state.selected_color = -1;
        changed = true;
      }
    }
  }
  if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) state.dragged_opacity = state.dragged_color = -1;
  if (state.dragged_opacity >= int(tf.opacities.size())) state.dragged_opacity = -1;
  if (state.dragged_color >= int(tf.colors.size())) state.dragged_color = -1;
  const size_t color_count = tf.categorical ? tf.labels.size() : tf.colors.size();
  if (state.selected_color >= int(color_count)) state.selected_color = -1;
  if (state.dragged_opacity >= 0) {
    OpacityPoint& p = tf.opacities[size_t(state.dragged_opacity)];
    const double x = clamp_between_neighbours(tf.opacities, state.dragged_opacity, axis.to_value(mouse.x), axis);
    const double alpha = std::clamp(1.0 - double((mouse.y - curve_top) / curve_height), 0.0, 1.0);
    if (x != p.x || alpha != p.alpha) {
      p.x = x;
      p.alpha = alpha;
      changed = true;
    }
  }
  if (state.dragged_color >= 0) {
    ColorPoint& p = tf.colors[size_t(state.dragged_color)];
    const double x = clamp_between_neighbours(tf.colors, state.dragged_color, axis.to_value(mouse.x), axis);
    if (x != p.x) {
      p.x = x;
      changed = true;
    }
  }

  // Drawing: colour under the opacity curve, the histogram, the boundaries,
  // the curve and its points; then the colour bar and its markers.
  const float right = origin.x + params.width;
  draw->AddRectFilled(ImVec2(origin.x, curve_top), ImVec2(right, curve_top + curve_height), IM_COL32(30, 30, 34, 255));
  std::vector<ImVec2> curve;
  for (int column = 0; column <= int(params.width); ++column) {
    const float x = origin.x + float(column);
    const double value = axis.to_value(x);
    const float y = alpha_y(opacity_at(tf, value));
    if (column < int(params.width))
      draw->AddRectFilled(ImVec2(x, y), ImVec2(x + 1, curve_top + curve_height), to_color(shown_color(tf, value), 0.45f));
    curve.push_back(ImVec2(x, y));
  }
  draw_histogram(draw, histogram, axis, curve_top, curve_height);
  for (double b : params.boundaries) {
    const float x = axis.to_x(b);
    draw->AddLine(ImVec2(x, curve_top), ImVec2(x, curve_top + curve_height), IM_COL32(255, 170, 40, 200), 1.0f);
  }
  draw->AddPolyline(curve.data(), int(curve.size()), IM_COL32(255, 255, 255, 230), ImDrawFlags_None, 1.5f);
  for (size_t i = 0; i < tf.opacities.size(); ++i) {
    const ImVec2 p = opacity_position(tf.opacities[i]);
    const bool active = int(i) == state.dragged_opacity;
    draw->AddCircleFilled(p, active ? 5.5f : 4.5f, to_color(shown_color(tf, tf.opacities[i].x)));
    draw->AddCircle(p, active ? 5.5f : 4.5f, active ? IM_COL32(255, 230, 0, 255) : IM_COL32(255, 255, 255, 255));
  }
  for (int column = 0; column < int(params.width); ++column) {
    const float x = origin.x + float(column);
    draw->AddRectFilled(ImVec2(x, bar_top), ImVec2(x + 1, bar_top + kBarHeight), to_color(shown_color(tf, axis.to_value(x))));
  }
  for (size_t i = 0; i < color_count; ++i) {
    const double x = tf.categorical ? tf.labels[i].value : tf.colors[i].x;
    const glm::dvec3& rgb = tf.categorical ? tf.labels[i].rgb : tf.colors[i].rgb;
    const ImVec2 c(axis.to_x(x), marker_top + 0.5f * kMarkerHeight);
    const bool selected = int(i) == state.selected_color;
    const ImVec2 a(c.x, marker_top), b(c.x - 5, marker_top + kMarkerHeight), d(c.x + 5, marker_top + kMarkerHeight);
    draw->AddTriangleFilled(a, b, d, to_color(rgb));
    draw->AddTriangle(a, b, d, selected ? IM_COL32(255, 230, 0, 255) : IM_COL32(255, 255, 255, 255), 1.0f);
  }
  draw->AddText(ImVec2(origin.x + 4, curve_top + 2), IM_COL32(200, 200, 200, 160), "log count");

  char text[96];
  std::snprintf(text, sizeof text, "%.6g", axis.min);
  ImGui::TextUnformatted(text);
  std::snprintf(text, sizeof text, "%.6g", axis.max);
  ImGui::SameLine(params.width - ImGui::CalcTextSize(text).x);
  ImGui::TextUnformatted(text);
  if (hovered) {
    const double value = axis.to_value(mouse.x);
    ImGui::SetTooltip("value %.6g\nopacity %.3f", value, opacity_at(tf, value));
  }
  if (state.selected_color >= 0) {
    glm::dvec3& color = tf.categorical ? tf.labels[size_t(state.selected_color)].rgb
                                       : tf.colors[size_t(state.selected_color)].rgb;
    float rgb[3] = {float(color.x), float(color.y), float(color.z)};
    if (ImGui::ColorEdit3(tf.categorical ? "label colour" : "colour point", rgb)) {
      color = glm::dvec3(rgb[0], rgb[1], rgb[2]);
      changed = true;
    }
    if (tf.categorical) ImGui::TextDisabled("%s", tf.labels[size_t(state.selected_color)].annotation.c_str());
  }
  return changed;
}

}  // namespace lamina
