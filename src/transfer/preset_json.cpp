// ParaView colour-map preset JSON (SPEC 2): reading and writing transfer
// functions, single presets and collections.
#include "lamina/transfer/transfer_function.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "lamina/common/error.h"

namespace lamina {

namespace {

std::string_view space_name(ColorSpace space) {
  switch (space) {
    case ColorSpace::rgb: return "RGB";
    case ColorSpace::hsv: return "HSV";
    case ColorSpace::lab: return "Lab";
    case ColorSpace::diverging: return "Diverging";
    case ColorSpace::step: return "Step";
    case ColorSpace::ciede2000: return "CIELAB";
  }
  return "RGB";
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return text;
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; keep the rest.
std::string json_problem(const nlohmann::json::exception& e) {
  std::string what = e.what();
  const size_t bracket = what.find("] ");
  if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
  std::replace(what.begin(), what.end(), '\n', ' ');
  return what;
}

// A list of finite numbers whose length is a positive multiple of `stride`.
std::vector<double> number_list(const nlohmann::json& preset, const char* key, size_t stride,
                                const std::string& source) {
  if (!preset.contains(key)) throw_bad_input(source, std::string("no \"") + key + "\" list");
  const nlohmann::json& list = preset.at(key);
  if (!list.is_array()) throw_bad_input(source, std::string("\"") + key + "\" is not a list");
  if (list.empty()) throw_bad_input(source, std::string("\"") + key + "\" is empty");
  if (list.size() % stride != 0) {
    throw_bad_input(source, std::string("\"") + key + "\" holds " + std::to_string(list.size()) +
                                " numbers, not a multiple of " + std::to_string(stride));
  }
  std::vector<double> values;
  values.reserve(list.size());
  for (size_t i = 0; i < list.size(); i++) {
    if (!list[i].is_number()) {
      throw_bad_input(source, std::string("\"") + key + "\" entry " + std::to_string(i) + " is not a number");
    }
    const double v = list[i].get<double>();
    if (!std::isfinite(v)) {
      throw_bad_input(source, std::string("\"") + key + "\" entry " + std::to_string(i) + " is not finite");
    }
    values.push_back(v);
  }
  return values;
}

void check_unit(double v, const std::string& what, const std::string& source) {
  if (v < 0.0 || v > 1.0) {
    std::ostringstream out;
    out << what << " is " << v << ", outside [0, 1]";
    throw_bad_input(source, out.str());
  }
}

template <typename Point>
void check_sorted(const std::vector<Point>& points, const char* key, const std::string& source) {
  for (size_t i = 1; i < points.size(); i++) {
    if (points[i].x < points[i - 1].x) {
      std::ostringstream out;
      out << "\"" << key << "\" x values are not sorted: point " << i << " (x = " << points[i].x
          << ") comes after x = " << points[i - 1].x;
      throw_bad_input(source, out.str());
    }
  }
}

nlohmann::json parse_json(std::string_view json, const std::string& source) {
  try {
    return nlohmann::json::parse(json.begin(), json.end());
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(source, "not valid JSON: " + json_problem(e));
  }
}

ColorSpace parse_color_space(const nlohmann::json& space, const std::string& source) {
  if (!space.is_string()) throw_bad_input(source, "\"ColorSpace\" is not a string");
  const std::string name = lowercase(space.get<std::string>());
  if (name == "rgb") return ColorSpace::rgb;
  if (name == "hsv") return ColorSpace::hsv;
  if (name == "lab") return ColorSpace::lab;
  if (name == "diverging") return ColorSpace::diverging;
  if (name == "step") return ColorSpace::step;
  // ParaView writes "CIELAB"; its proxy and VTK call the same space these.
  if (name == "cielab" || name == "lab/ciede2000" || name == "lab_ciede2000") return ColorSpace::ciede2000;
  throw_bad_input(source, "unsupported \"ColorSpace\" " + quote(space.get<std::string>()) +
                              " (RGB, HSV, Lab, Diverging, Step or CIELAB)");
}

glm::dvec3 parse_rgb(const std::vector<double>& v, size_t i, const std::string& what, const std::string& source) {
  const glm::dvec3 rgb{v[i], v[i + 1], v[i + 2]};
  for (int c = 0; c < 3; c++) check_unit(rgb[c], what + " colour", source);
  return rgb;
}

// ParaView writes each annotation as a pair: the value and its text.
std::vector<Label> parse_annotations(const nlohmann::json& list, const std::string& source) {
  if (!list.is_array()) throw_bad_input(source, "\"Annotations\" is not a list");
  if (list.size() % 2 != 0) throw_bad_input(source, "\"Annotations\" does not hold value/text pairs");
  std::vector<Label> labels;
  for (size_t i = 0; i < list.size(); i += 2) {
    const std::string which = "\"Annotations\" entry " + std::to_string(i / 2);
    const nlohmann::json& value = list[i];
    double x = 0;
    if (value.is_number()) {
      x = value.get<double>();
    } else if (value.is_string()) {
      const std::string text = value.get<std::string>();
      size_t used = 0;
      try {
        x = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) throw_bad_input(source, which + " value " + quote(text) + " is not a number");
    } else {
      throw_bad_input(source, which + " value is not a number");
    }
    if (!std::isfinite(x)) throw_bad_input(source, which + " value is not finite");
    // ParaView's own export writes numeric texts as numbers.
    const nlohmann::json& text = list[i + 1];
    if (!text.is_string() && !text.is_number()) throw_bad_input(source, which + " text is not a string");
    labels.push_back({x, glm::dvec3(0.0), text.is_string() ? text.get<std::string>() : text.dump()});
  }
  return labels;
}

// Colour i % n to label i (vtkColorTransferFunction's indexed lookup), then
// the labels sorted by value; a value given twice is an error.
void colour_labels(TransferFunction& tf, const std::string& source) {
  for (size_t i = 0; i < tf.labels.size(); i++) tf.labels[i].rgb = tf.indexed_colors[i % tf.indexed_colors.size()];
  std::stable_sort(tf.labels.begin(), tf.labels.end(), [](const Label& a, const Label& b) { return a.value < b.value; });
  for (size_t i = 1; i < tf.labels.size(); i++) {
    if (tf.labels[i].value == tf.labels[i - 1].value) {
      std::ostringstream out;
      out << "label value " << tf.labels[i].value << " is annotated twice";
      throw_bad_input(source, out.str());
    }
  }
}

TransferFunction parse_preset(const nlohmann::json& document, const std::string& source) {
  if (!document.is_object()) throw_bad_input(source, "not a ParaView preset (expected a JSON object)");
  TransferFunction tf;
  if (document.contains("Name")) {
    if (!document["Name"].is_string()) throw_bad_input(source, "\"Name\" is not a string");
    tf.name = document["Name"].get<std::string>();
  }
  if (document.contains("ColorSpace")) tf.color_space = parse_color_space(document["ColorSpace"], source);
  if (document.contains("HSVWrap")) {
    const nlohmann::json& wrap = document["HSVWrap"];
    if (!wrap.is_boolean() && !wrap.is_number_integer()) throw_bad_input(source, "\"HSVWrap\" is not true/false or 0/1");
    tf.hsv_wrap = wrap.is_boolean() ? wrap.get<bool>() : wrap.get<int64_t>() != 0;
  }
  if (document.contains("OpacityUnitDistance")) {
    const nlohmann::json& d = document["OpacityUnitDistance"];
    if (!d.is_number() || !std::isfinite(d.get<double>()) || d.get<double>() <= 0.0) {
      throw_bad_input(source, "\"OpacityUnitDistance\" must be a finite number > 0");
    }
    tf.opacity_unit_distance = d.get<double>();
  }
  if (document.contains("NanColor")) {
    const std::vector<double> nan = number_list(document, "NanColor", 3, source);
    if (nan.size() != 3) throw_bad_input(source, "\"NanColor\" must hold 3 numbers");
    tf.nan_color = parse_rgb(nan, 0, "\"NanColor\"", source);
  }

  if (document.contains("IndexedColors")) {
    tf.categorical = true;
    const std::vector<double> colors = number_list(document, "IndexedColors", 3, source);
    for (size_t i = 0; i < colors.size(); i += 3) {
      tf.indexed_colors.push_back(parse_rgb(colors, i, "\"IndexedColors\" entry " + std::to_string(i / 3), source));
    }
    if (document.contains("Annotations")) {
      tf.labels = parse_annotations(document["Annotations"], source);
      colour_labels(tf, source);
    }
  } else {
    if (document.contains("Annotations")) throw_bad_input(source, "\"Annotations\" without \"IndexedColors\"");
    if (!document.contains("RGBPoints")) throw_bad_input(source, "no \"RGBPoints\" list (nor \"IndexedColors\")");
    const std::vector<double> rgb_points = number_list(document, "RGBPoints", 4, source);
    for (size_t i = 0; i < rgb_points.size(); i += 4) {
      tf.colors.push_back({rgb_points[i], parse_rgb(rgb_points, i + 1, "\"RGBPoints\" point " + std::to_string(i / 4), source)});
    }
    check_sorted(tf.colors, "RGBPoints", source);
  }

  // Without "Points" a colour map: place_on_volume gives it an opacity.
  if (document.contains("Points")) {
    const std::vector<double> points = number_list(document, "Points", 4, source);
    for (size_t i = 0; i < points.size(); i += 4) {
      OpacityPoint p{points[i], points[i + 1], points[i + 2], points[i + 3]};
      const std::string which = "\"Points\" point " + std::to_string(i / 4);
      check_unit(p.alpha, which + " opacity", source);
      if (!(p.midpoint > 0.0 && p.midpoint < 1.0)) {
        std::ostringstream out;
        out << which << " midpoint is " << p.midpoint << ", outside (0, 1)";
        throw_bad_input(source, out.str());
      }
      check_unit(p.sharpness, which + " sharpness", source);
      tf.opacities.push_back(p);
    }
    check_sorted(tf.opacities, "Points", source);
  }
  return tf;
}

std::string read_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw_bad_input(path, std::filesystem::exists(path, error) ? "not a regular file" : "no such file");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw_bad_input(path, "cannot open for reading");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw_bad_input(path, "read failed");
  return text.str();
}

}  // namespace

std::string_view color_space_name(ColorSpace space) { return space_name(space); }

TransferFunction parse_transfer_function(std::string_view json, const std::string& source) {
  nlohmann::json document = parse_json(json, source);
  if (document.is_array()) {
    if (document.size() != 1) {
      throw_bad_input(source, "a preset list must hold exactly one preset, this one holds " +
                                  std::to_string(document.size()) + " (select one with FILE:NAME)");
    }
    nlohmann::json first = std::move(document[0]);
    document = std::move(first);
  }
  return parse_preset(document, source);
}

TransferFunction load_transfer_function(const std::string& path) { return parse_transfer_function(read_file(path), path); }

std::vector<TransferFunction> parse_preset_collection(std::string_view json, const std::string& source) {
  const nlohmann::json document = parse_json(json, source);
  if (document.is_object()) return {parse_preset(document, source)};
  if (!document.is_array()) throw_bad_input(source, "not a ParaView preset file (expected a list of presets)");
  if (document.empty()) throw_bad_input(source, "the preset list is empty");
  std::vector<TransferFunction> presets;
  presets.reserve(document.size());
  for (size_t i = 0; i < document.size(); i++) {
    std::string which = source + ": preset " + std::to_string(i);
    const nlohmann::json& entry = document[i];
    if (entry.is_object() && entry.contains("Name") && entry["Name"].is_string()) {
      which += " " + quote(entry["Name"].get<std::string>());
    }
    presets.push_back(parse_preset(entry, which));
  }
  return presets;
}

std::vector<TransferFunction> load_preset_collection(const std::string& path) {
  return parse_preset_collection(read_file(path), path);
}

TransferFunction select_preset(const std::vector<TransferFunction>& presets, std::string_view name,
                               const std::string& source) {
  for (const TransferFunction& tf : presets)
    if (tf.name == name) return tf;
  // A case-insensitive match, when there is exactly one, is what was meant.
  const std::string wanted = lowercase(std::string(name));
  const TransferFunction* folded = nullptr;
  int matches = 0;
  for (const TransferFunction& tf : presets) {
    if (lowercase(tf.name) == wanted) {
      folded = &tf;
      matches++;
    }
  }
  if (matches == 1) return *folded;
  std::string similar;
  int shown = 0;
  for (const TransferFunction& tf : presets) {
    if (shown < 3 && !wanted.empty() && lowercase(tf.name).find(wanted.substr(0, 3)) != std::string::npos) {
      similar += (shown++ ? ", " : " (similar: ") + quote(tf.name);
    }
  }
  if (shown) similar += ")";
  throw_bad_input(source, "no preset named " + quote(name) + " among its " + std::to_string(presets.size()) +
                              similar + "; 'lamina presets " + source + "' lists them");
}

std::string to_json(const TransferFunction& tf) {
  nlohmann::json preset = {{"Name", tf.name}, {"ColorSpace", space_name(tf.color_space)}};
  if (tf.categorical) {
    nlohmann::json colors = nlohmann::json::array(), annotations = nlohmann::json::array();
    // One colour per label in label order, so the file needs no modulo.
    for (const Label& l : tf.labels) {
      for (double v : {l.rgb.x, l.rgb.y, l.rgb.z}) colors.push_back(v);
      std::ostringstream value;
      value.precision(17);
      value << l.value;
      annotations.push_back(value.str());
      annotations.push_back(l.annotation);
    }
    if (tf.labels.empty()) {
      for (const glm::dvec3& c : tf.indexed_colors)
        for (double v : {c.x, c.y, c.z}) colors.push_back(v);
    } else {
      preset["Annotations"] = annotations;
    }
    preset["IndexedColors"] = colors;
  } else {
    nlohmann::json rgb_points = nlohmann::json::array();
    for (const ColorPoint& p : tf.colors) {
      for (double v : {p.x, p.rgb.x, p.rgb.y, p.rgb.z}) rgb_points.push_back(v);
    }
    preset["RGBPoints"] = rgb_points;
  }
  if (!tf.opacities.empty()) {
    nlohmann::json points = nlohmann::json::array();
    for (const OpacityPoint& p : tf.opacities) {
      for (double v : {p.x, p.alpha, p.midpoint, p.sharpness}) points.push_back(v);
    }
    preset["Points"] = points;
  }
  preset["NanColor"] = {tf.nan_color.x, tf.nan_color.y, tf.nan_color.z};
  if (tf.hsv_wrap) preset["HSVWrap"] = true;
  if (tf.opacity_unit_distance) preset["OpacityUnitDistance"] = *tf.opacity_unit_distance;
  // ParaView writes preset files as a list of presets.
  return nlohmann::json::array({preset}).dump(2) + "\n";
}

void save_transfer_function(const std::string& path, const TransferFunction& tf) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw_bad_input(path, "cannot open for writing");
  file << to_json(tf);
  file.close();
  if (!file) throw_bad_input(path, "write failed");
}

}  // namespace lamina
