#include "lamina/serve/protocol.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lamina/common/error.h"

namespace lamina {

namespace {

using nlohmann::json;

// Every refusal is one line, prefixed so the page can show it as it is.
[[noreturn]] void refuse(const std::string& why) { throw Error(ErrorKind::bad_input, "message: " + why); }

// A bound as a person writes it: 0.01, 100, 1e+06.
std::string bound(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

const json& member(const json& object, const char* name) {
  static const json null;
  const auto it = object.find(name);
  return it == object.end() ? null : *it;
}

double number(const json& value, const char* name, double lo, double hi, double fallback) {
  if (value.is_null()) return fallback;
  if (!value.is_number()) refuse(std::string(name) + ": expected a number");
  const double x = value.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    refuse(std::string(name) + ": expected " + bound(lo) + " .. " + bound(hi));
  return x;
}

int integer(const json& value, const char* name, int lo, int hi, int fallback) {
  if (value.is_null()) return fallback;
  if (!value.is_number_integer()) refuse(std::string(name) + ": expected an integer");
  const int64_t x = value.get<int64_t>();
  if (x < lo || x > hi) refuse(std::string(name) + ": expected " + std::to_string(lo) + " .. " + std::to_string(hi));
  return int(x);
}

bool boolean(const json& value, const char* name, bool fallback) {
  if (value.is_null()) return fallback;
  if (!value.is_boolean()) refuse(std::string(name) + ": expected true or false");
  return value.get<bool>();
}

std::vector<double> numbers(const json& value, const char* name, size_t min_count, size_t max_count, double lo,
                            double hi) {
  if (!value.is_array() || value.size() < min_count || value.size() > max_count)
    refuse(std::string(name) + ": expected a list of " + std::to_string(min_count) +
           (max_count > min_count ? " .. " + std::to_string(max_count) : std::string()) + " numbers");
  std::vector<double> out;
  for (const json& v : value) out.push_back(number(v, name, lo, hi, 0));
  return out;
}

glm::dvec3 vec3(const json& value, const char* name, double lo, double hi, glm::dvec3 fallback) {
  if (value.is_null()) return fallback;
  const std::vector<double> v = numbers(value, name, 3, 3, lo, hi);
  return {v[0], v[1], v[2]};
}

void check_members(const json& object, const char* what, std::initializer_list<const char*> known) {
  if (!object.is_object()) refuse(std::string(what) + ": expected an object");
  for (auto it = object.begin(); it != object.end(); ++it)
    if (std::find_if(known.begin(), known.end(), [&](const char* k) { return it.key() == k; }) == known.end())
      refuse(std::string(what) + ": unknown member \"" + it.key().substr(0, 40) + "\"");
}

ViewState view_state(const json& j, const ServeLimits& limits) {
  check_members(j, "state",
                {"volume", "azimuth", "elevation", "zoom", "pan", "perspective", "width", "height", "mode", "rate",
                 "shading", "mip", "preset", "opacity", "background", "crosshair"});
  ViewState s;
  s.volume = integer(member(j, "volume"), "volume", 0, limits.volume_count - 1, 0);
  CameraParams& c = s.camera;
  c.azimuth = number(member(j, "azimuth"), "azimuth", -1e6, 1e6, 0);
  c.elevation = number(member(j, "elevation"), "elevation", -90, 90, 0);
  c.zoom = number(member(j, "zoom"), "zoom", 0.01, 100, 1);
  if (const json& pan = member(j, "pan"); !pan.is_null()) {
    const std::vector<double> p = numbers(pan, "pan", 2, 2, -100, 100);
    c.pan_x = p[0];
    c.pan_y = p[1];
  }
  c.perspective = boolean(member(j, "perspective"), "perspective", false);
  c.width = integer(member(j, "width"), "width", 1, limits.max_image_size, 512);
  c.height = integer(member(j, "height"), "height", 1, limits.max_image_size, 512);
  if (const json& mode = member(j, "mode"); !mode.is_null()) {
    if (!mode.is_string() || (mode != "slice3d" && mode != "slice2d" && mode != "splat"))
      refuse("mode: expected slice3d, slice2d or splat");
    s.mode = mode.get<std::string>();
  }
  s.rate = number(member(j, "rate"), "rate", 0.05, 16, 2);
  s.shading = boolean(member(j, "shading"), "shading", false);
  s.mip = boolean(member(j, "mip"), "mip", false);
  if (s.shading && s.mip) refuse("shading: cannot be combined with mip");
  if (const json& preset = member(j, "preset"); !preset.is_null()) {
    if (!preset.is_string()) refuse("preset: expected a name");
    s.preset = preset.get<std::string>();
    if (!s.preset.empty() && std::find(limits.presets.begin(), limits.presets.end(), s.preset) == limits.presets.end())
      refuse("preset: not one of the server's presets");
  }
  if (const json& opacity = member(j, "opacity"); !opacity.is_null()) {
    const size_t max = 2 * size_t(limits.max_opacity_points);
    const std::vector<double> v = numbers(opacity, "opacity", 0, max, -1e300, 1e300);
    if (v.size() % 2 == 1) refuse("opacity: expected X, A pairs");
    for (size_t i = 0; i < v.size(); i += 2) {
      if (v[i + 1] < 0 || v[i + 1] > 1) refuse("opacity: alpha outside [0, 1]");
      if (i > 0 && !(v[i] > v[i - 2])) refuse("opacity: x values must increase");
      s.opacity.push_back({.x = v[i], .alpha = v[i + 1]});
    }
  }
  s.background = vec3(member(j, "background"), "background", 0, 1, glm::dvec3(0.0));
  s.crosshair = vec3(member(j, "crosshair"), "crosshair", 0, 1, glm::dvec3(0.5));
  return s;
}

json parse_object(std::string_view text, const ServeLimits& limits) {
  if (int64_t(text.size()) > limits.max_message_bytes)
    refuse("too large (" + std::to_string(text.size()) + " bytes, at most " +
           std::to_string(limits.max_message_bytes) + ")");
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) refuse("not JSON");
  return j;
}

}  // namespace

ClientMessage parse_client_message(std::string_view text, const ServeLimits& limits) {
  const json j = parse_object(text, limits);
  if (!j.is_object()) refuse("expected an object");
  const json& type = member(j, "type");
  if (!type.is_string()) refuse("type: expected view, slices, histogram or ack");
  ClientMessage m;
  if (type == "view") {
    check_members(j, "view", {"type", "seq", "interacting", "state"});
    m.type = MessageType::view;
    m.interacting = boolean(member(j, "interacting"), "interacting", false);
  } else if (type == "slices") {
    check_members(j, "slices", {"type", "seq", "state"});
    m.type = MessageType::slices;
  } else if (type == "histogram") {
    // Only the volume and the preset of a state.
    check_members(j, "histogram", {"type", "seq", "volume", "preset"});
    m.type = MessageType::histogram;
    json state = json::object();
    for (const char* k : {"volume", "preset"})
      if (j.contains(k)) state[k] = j[k];
    m.state = view_state(state, limits);
  } else if (type == "ack") {
    check_members(j, "ack", {"type", "frame"});
    m.type = MessageType::ack;
    const json& frame = member(j, "frame");
    if (!frame.is_number_integer() || frame.get<int64_t>() < 0) refuse("frame: expected an integer >= 0");
    m.frame = frame.get<int64_t>();
  } else {
    refuse("type: expected view, slices, histogram or ack");
  }
  if (const json& seq = member(j, "seq"); !seq.is_null()) {
    if (!seq.is_number_integer() || seq.get<int64_t>() < 0) refuse("seq: expected an integer >= 0");
    m.seq = seq.get<int64_t>();
  }
  if (m.type == MessageType::view || m.type == MessageType::slices) {
    const json& state = member(j, "state");
    if (state.is_null()) refuse("state: missing");
    m.state = view_state(state, limits);
  }
  return m;
}

ViewState parse_view_state(std::string_view text, const ServeLimits& limits) {
  return view_state(parse_object(text, limits), limits);
}

std::string to_json(const ViewState& s) {
  json opacity = json::array();
  for (const OpacityPoint& p : s.opacity) {
    opacity.push_back(p.x);
    opacity.push_back(p.alpha);
  }
  const CameraParams& c = s.camera;
  const json j = {{"volume", s.volume},
                  {"azimuth", c.azimuth},
                  {"elevation", c.elevation},
                  {"zoom", c.zoom},
                  {"pan", {c.pan_x, c.pan_y}},
                  {"perspective", c.perspective},
                  {"width", c.width},
                  {"height", c.height},
                  {"mode", s.mode},
                  {"rate", s.rate},
                  {"shading", s.shading},
                  {"mip", s.mip},
                  {"preset", s.preset},
                  {"opacity", opacity},
                  {"background", {s.background.x, s.background.y, s.background.z}},
                  {"crosshair", {s.crosshair.x, s.crosshair.y, s.crosshair.z}}};
  return j.dump();
}

std::string binary_message(const std::string& header_json, std::string_view payload) {
  std::string out;
  const uint32_t n = uint32_t(header_json.size());
  for (int b = 0; b < 4; ++b) out.push_back(char((n >> (8 * b)) & 0xff));
  out += header_json;
  out.append(payload);
  return out;
}

std::string error_message(const std::string& text, int64_t seq) {
  return json{{"type", "error"}, {"seq", seq}, {"message", text}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace lamina
