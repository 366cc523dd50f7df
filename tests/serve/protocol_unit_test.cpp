// lamina serve's GL-free parts: the client messages, the token and the slice views.
#include <gtest/gtest.h>

#include <set>

#include "lamina/common/error.h"
#include "lamina/serve/protocol.h"
#include "lamina/serve/slices.h"
#include "lamina/serve/token.h"
#include "lamina/volume/array_volume.h"

namespace lamina {
namespace {

ServeLimits limits() {
  ServeLimits l;
  l.volume_count = 2;
  l.presets = {"default", "KAAMS"};
  return l;
}

std::string refusal(const std::string& text) {
  try {
    parse_client_message(text, limits());
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    return e.what();
  }
  return "accepted";
}

TEST(ServeProtocol, AViewWithEveryMemberRoundTrips) {
  const ClientMessage m = parse_client_message(
      R"({"type": "view", "seq": 7, "interacting": true, "state": {"volume": 1, "azimuth": 30.25, "elevation": -12,
          "zoom": 2, "pan": [0.125, -0.5], "perspective": true, "width": 640, "height": 480, "mode": "splat",
          "rate": 0.5, "mip": true, "preset": "KAAMS", "opacity": [0, 0, 10, 0.5], "background": [1, 1, 1],
          "crosshair": [0, 0.5, 1]}})",
      limits());
  EXPECT_EQ(m.type, MessageType::view);
  EXPECT_EQ(m.seq, 7);
  EXPECT_TRUE(m.interacting);
  const ViewState& s = m.state;
  EXPECT_EQ(s.volume, 1);
  EXPECT_EQ(s.camera.azimuth, 30.25);
  EXPECT_EQ(s.camera.pan_x, 0.125);
  EXPECT_EQ(s.camera.pan_y, -0.5);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.mode, "splat");
  EXPECT_EQ(s.preset, "KAAMS");
  ASSERT_EQ(s.opacity.size(), 2u);
  EXPECT_EQ(s.opacity[1].x, 10);
  EXPECT_EQ(s.opacity[1].alpha, 0.5);
  EXPECT_EQ(to_json(parse_view_state(to_json(s), limits())), to_json(s));
}

TEST(ServeProtocol, MissingMembersTakeTheirDefaults) {
  const ViewState s = parse_client_message(R"({"type": "view", "state": {}})", limits()).state;
  EXPECT_EQ(to_json(s), to_json(ViewState{}));
  EXPECT_EQ(parse_client_message(R"({"type": "ack", "frame": 3})", limits()).frame, 3);
}

TEST(ServeProtocol, RefusesPathsUnknownMembersAndValuesOutOfRange) {
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"volume": "/etc/passwd"}})"), "message: volume: expected an integer");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"volume": 2}})"), "message: volume: expected 0 .. 1");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"preset": "../presets.json"}})"),
            "message: preset: not one of the server's presets");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"path": "x"}})"), "message: state: unknown member \"path\"");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"width": 0}})"), "message: width: expected 1 .. 4096");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"shading": true, "mip": true}})"),
            "message: shading: cannot be combined with mip");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"opacity": [5, 0, 5, 1]}})"),
            "message: opacity: x values must increase");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {"opacity": [5, 2]}})"), "message: opacity: alpha outside [0, 1]");
  EXPECT_EQ(refusal(R"({"type": "view"})"), "message: state: missing");
  EXPECT_EQ(refusal(R"({"type": "open", "path": "/"})"), "message: type: expected view, slices, histogram or ack");
  EXPECT_EQ(refusal(R"({"type": "view", "state": {)"), "message: not JSON");
  EXPECT_EQ(refusal(std::string(70000, ' ')), "message: too large (70000 bytes, at most 65536)");
}

TEST(ServeProtocol, BinaryMessagesCarryTheirHeaderLength) {
  const std::string m = binary_message("{}", "JPEG");
  ASSERT_EQ(m.size(), 10u);
  EXPECT_EQ(m.substr(0, 4), std::string("\x02\x00\x00\x00", 4));
  EXPECT_EQ(m.substr(4), "{}JPEG");
}

TEST(ServeToken, Is128RandomBitsInHex) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string t = make_token();
    ASSERT_EQ(t.size(), 32u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos);
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 100u);
  const std::string t = make_token();
  EXPECT_TRUE(token_matches(t, t));
  EXPECT_FALSE(token_matches(t.substr(0, 31), t));
  EXPECT_FALSE(token_matches("", t));
  std::string other = t;
  other[31] = other[31] == '0' ? '1' : '0';
  EXPECT_FALSE(token_matches(other, t));
}

TEST(ServeSlices, AxesAndOrientation) {
  // value = i + 10 j + 100 k on a 3 x 4 x 5 grid.
  std::vector<uint8_t> bytes;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) bytes.push_back(uint8_t(i + 10 * j + 40 * k));
  ArrayVolumeParams params;
  params.spacing = glm::dvec3(1, 2, 3);
  const Volume v = make_array_volume(VoxelBuffer(bytes), VoxelType::u8, {3, 4, 5}, params);
  const ValueRange window{0, 255};
  const SliceImage axial = extract_slice(v, 2, {0.5, 0.5, 0.99}, window);
  EXPECT_EQ(axial.index, 4);
  EXPECT_EQ(axial.width, 3);
  EXPECT_EQ(axial.height, 4);
  EXPECT_EQ(axial.extent_y, 8);
  EXPECT_EQ(axial.pixels[0], 160);                     // top left: i 0, j 0
  EXPECT_EQ(axial.pixels[3 * 3 + 2], 2 + 30 + 160);   // bottom right: i 2, j 3
  const SliceImage coronal = extract_slice(v, 1, {0.5, 0.0, 0.5}, window);
  EXPECT_EQ(coronal.index, 0);
  EXPECT_EQ(coronal.height, 5);
  EXPECT_EQ(coronal.pixels[0], 160);                   // top row is the last z
  const SliceImage sagittal = extract_slice(v, 0, {1.0, 0.5, 0.5}, window);
  EXPECT_EQ(sagittal.index, 2);
  EXPECT_EQ(sagittal.width, 4);
  EXPECT_EQ(sagittal.pixels[4 * 4 + 3], 2 + 30);       // bottom right: j 3, k 0
}

}  // namespace
}  // namespace lamina
