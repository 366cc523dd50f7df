// The messages between `lamina serve` and its page (docs/serve.md lists
// them). GL-free, so the fuzz target parses exactly what the server parses.
//
// The client sends text frames of JSON, each an object with "type":
//   {"type": "view", "seq": N, "interacting": B, "state": VIEW}  draw this view
//   {"type": "slices", "seq": N, "state": VIEW}                  the three slices through state.crosshair
//   {"type": "histogram", "volume": I, "preset": NAME}           the volume's histogram, the preset on it
//   {"type": "ack", "frame": N}                                  frame N has arrived and is shown
// The server draws a client's next frame only once the client has
// acknowledged the last one, so a client that reads slowly gets fewer frames
// instead of taking the renderer's time from the others.
// A VIEW (also the page URL's fragment and the PNG download's "state") is
//   {"volume": I, "azimuth": D, "elevation": D, "zoom": D, "pan": [X, Y],
//    "perspective": B, "width": W, "height": H, "mode": "slice3d",
//    "rate": SAMPLES_PER_VOXEL, "shading": B, "mip": B, "preset": NAME,
//    "opacity": [X, A, X, A, ...], "background": [R, G, B], "crosshair": [U, V, W]}
// where every member is optional (its default below). Volumes are named by
// the index the server gave them and presets by the names it listed, never
// by a path; anything else, or a value out of range, is refused whole.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "lamina/geometry/camera.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {

// What the server accepts at all.
struct ServeLimits {
  int64_t max_message_bytes = 64 << 10;  // a client's text frame
  int max_image_size = 4096;             // width and height of a view
  int max_opacity_points = 256;
  int volume_count = 1;                  // valid indices: [0, volume_count)
  std::vector<std::string> presets;      // valid preset names
};

// One view of one volume, as the page holds it.
struct ViewState {
  int volume = 0;
  CameraParams camera{.width = 512, .height = 512};  // azimuth, elevation, zoom, pan, perspective, size
  std::string mode = "slice3d";          // slice3d, slice2d or splat
  double rate = 2;                       // samples per voxel along the view (the sample distance: spacing / rate)
  bool shading = false;
  bool mip = false;
  std::string preset;                    // empty: the volume's default
  std::vector<OpacityPoint> opacity;     // data values; empty: the preset's own
  glm::dvec3 background{0.0};
  glm::dvec3 crosshair{0.5};             // the slice views' common point, in [0, 1] of the volume's extent
};

enum class MessageType { view, slices, histogram, ack };

struct ClientMessage {
  MessageType type = MessageType::view;
  int64_t seq = 0;          // echoed in the answer, so the page knows which view a frame shows
  bool interacting = false; // the view is being dragged
  ViewState state;          // view, slices; histogram: only volume and preset
  int64_t frame = 0;        // ack: the frame's number (its header's "frame")
};

// Parses one client text frame. Throws a bad-input lamina::Error with one
// line ("message: ...") for anything malformed, oversized or out of range.
ClientMessage parse_client_message(std::string_view text, const ServeLimits& limits);
// A VIEW alone (the PNG download's "state" parameter).
ViewState parse_view_state(std::string_view text, const ServeLimits& limits);
// The VIEW's JSON, which parse_view_state reads back to the same state.
std::string to_json(const ViewState& state);

// The server's answers that carry no image are JSON text frames; an image
// travels as one binary frame: a 4-byte little-endian length, that many
// bytes of JSON header, then the image file (JPEG or PNG).
std::string binary_message(const std::string& header_json, std::string_view payload);
// {"type": "error", "seq": N, "message": TEXT}
std::string error_message(const std::string& text, int64_t seq);

}  // namespace lamina
