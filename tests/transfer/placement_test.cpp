// ParaView presets meeting a volume: colour maps rescaled to the
// data range with ParaView's default opacity, absolute values kept on
// request, a given opacity, full transfer functions left in data values,
// categorical presets coloured per label, and preset collections by name.
#include <gtest/gtest.h>

#include "lamina/common/error.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {
namespace {

// A u8 volume holding `values` (x fastest, one row).
Volume u8_volume(const std::vector<uint8_t>& values) {
  Volume v;
  v.dims = {int(values.size()), 1, 1};
  v.type = VoxelType::u8;
  v.voxels = values;
  v.source = "labels.raw";
  update_stored_range(v);
  return v;
}

const char* kViridisLike = R"({"Name": "map", "ColorSpace": "Lab", "NanColor": [1, 1, 0],
                                "RGBPoints": [-1, 0, 0, 0.5, 0, 0, 1, 0, 1, 1, 1, 0]})";

TEST(Placement, ColourMapIsRescaledToTheDataRangeWithParaViewsDefaultOpacity) {
  const Volume volume = u8_volume({10, 20, 110});
  const TransferFunction tf = place_on_volume(parse_transfer_function(kViridisLike, "map.json"), volume);
  ASSERT_EQ(tf.colors.size(), 3u);
  EXPECT_EQ(tf.colors[0].x, 10);
  EXPECT_EQ(tf.colors[1].x, 60);
  EXPECT_EQ(tf.colors[2].x, 110);
  // 0,0 -> 1,1 (midpoint 0.5, sharpness 0) over the range.
  ASSERT_EQ(tf.opacities.size(), 2u);
  EXPECT_EQ(opacity_at(tf, 10), 0.0);
  EXPECT_DOUBLE_EQ(opacity_at(tf, 35), 0.25);
  EXPECT_EQ(opacity_at(tf, 110), 1.0);
  EXPECT_EQ(color_at(tf, std::nan("")), glm::dvec3(1, 1, 0));
  // Saved, it is a full transfer function in data values that loads back unchanged.
  const TransferFunction back = place_on_volume(parse_transfer_function(to_json(tf), "saved.json"), volume);
  EXPECT_EQ(back.colors[1].x, 60);
  EXPECT_EQ(back.opacities.size(), 2u);
  EXPECT_EQ(back.nan_color, tf.nan_color);
}

TEST(Placement, AbsoluteKeepsTheMapsValuesAndAGivenOpacityWins) {
  const Volume volume = u8_volume({10, 20, 110});
  PlacementParams params;
  params.absolute = true;
  params.opacity = parse_opacity_points("100:1,0:0", "--opacity");
  const TransferFunction tf = place_on_volume(parse_transfer_function(kViridisLike, "map.json"), volume, params);
  EXPECT_EQ(tf.colors[0].x, -1);
  EXPECT_EQ(tf.colors[2].x, 1);
  ASSERT_EQ(tf.opacities.size(), 2u);
  EXPECT_EQ(tf.opacities[0].x, 0);  // sorted
  EXPECT_DOUBLE_EQ(opacity_at(tf, 50), 0.5);
}

TEST(Placement, FullTransferFunctionStaysInDataValues) {
  const Volume volume = u8_volume({10, 20, 110});
  const TransferFunction tf = place_on_volume(
      parse_transfer_function(R"({"RGBPoints": [0, 0, 0, 0, 255, 1, 1, 1], "Points": [0, 0, 0.5, 0, 255, 1, 0.5, 0]})",
                              "full.json"),
      volume);
  EXPECT_EQ(tf.colors[1].x, 255);
  EXPECT_DOUBLE_EQ(opacity_at(tf, 51), 0.2);
}

TEST(Placement, CategoricalColoursEachLabel) {
  const Volume volume = u8_volume({0, 3, 7, 3});
  // No annotations: the volume's values are the labels, colours in turn (modulo).
  const TransferFunction tf = place_on_volume(
      parse_transfer_function(R"({"IndexedColors": [1, 0, 0, 0, 1, 0], "NanColor": [0, 0, 1]})", "c.json"), volume);
  ASSERT_EQ(tf.labels.size(), 3u);
  EXPECT_EQ(color_at(tf, 0), glm::dvec3(1, 0, 0));
  EXPECT_EQ(color_at(tf, 3), glm::dvec3(0, 1, 0));
  EXPECT_EQ(color_at(tf, 7), glm::dvec3(1, 0, 0));
  // Between labels there is no colour of its own: the NaN colour.
  EXPECT_EQ(color_at(tf, 5), glm::dvec3(0, 0, 1));
  // Annotations pick the labels and their order; opacity per label.
  PlacementParams params;
  params.opacity = parse_opacity_points("0:0,3:0.25,7:1", "--opacity");
  const TransferFunction annotated = place_on_volume(
      parse_transfer_function(R"({"IndexedColors": [1, 0, 0, 0, 1, 0],
                                  "Annotations": [7, "seven", "3", "three"]})", "a.json"),
      volume, params);
  EXPECT_EQ(color_at(annotated, 7), glm::dvec3(1, 0, 0));
  EXPECT_EQ(color_at(annotated, 3), glm::dvec3(0, 1, 0));
  EXPECT_EQ(color_at(annotated, 0), kVtkNanColor);
  EXPECT_EQ(opacity_at(annotated, 3), 0.25);
  EXPECT_EQ(opacity_at(annotated, 7), 1.0);
  // It saves and loads back as the same labels.
  const TransferFunction back = parse_transfer_function(to_json(annotated), "saved.json");
  ASSERT_EQ(back.labels.size(), 2u);
  EXPECT_EQ(back.labels[0].value, 3);
  EXPECT_EQ(back.labels[0].annotation, "three");
  EXPECT_EQ(color_at(back, 7), glm::dvec3(1, 0, 0));
}

TEST(Placement, CategoricalNeedsIntegerLabels) {
  Volume v = u8_volume({0, 1});
  v.rescale_slope = 0.5;
  try {
    place_on_volume(parse_transfer_function(R"({"IndexedColors": [1, 0, 0]})", "c.json"), v);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("labels.raw: value 0.5 is not an integer label"), std::string::npos) << e.what();
  }
}

TEST(Placement, CollectionsSelectByName) {
  const std::vector<TransferFunction> presets = parse_preset_collection(
      R"js([{"Name": "Viridis (matplotlib)", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
            {"Name": "Jet", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])js",
      "all.json");
  ASSERT_EQ(presets.size(), 2u);
  EXPECT_EQ(select_preset(presets, "Jet", "all.json").colors[0].rgb, glm::dvec3(0, 0, 1));
  EXPECT_EQ(select_preset(presets, "viridis (MATPLOTLIB)", "all.json").name, "Viridis (matplotlib)");
  try {
    select_preset(presets, "Viridian", "all.json");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "all.json: no preset named 'Viridian' among its 2 (similar: 'Viridis (matplotlib)'); "
              "'lamina presets all.json' lists them");
  }
  // A broken preset is named by its place and name.
  try {
    parse_preset_collection(R"([{"Name": "ok", "RGBPoints": [0, 0, 0, 0]}, {"Name": "bad\nname", "RGBPoints": 3}])",
                            "all.json");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "all.json: preset 1 'bad\\nname': \"RGBPoints\" is not a list");
  }
}

TEST(Placement, OpacityPointsAreCheckedAsAFlag) {
  for (const char* bad : {"", "1", "1:2", "a:0.5", "1:0.5,", "1:nan"}) {
    try {
      parse_opacity_points(bad, "--opacity");
      ADD_FAILURE() << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::usage) << bad;
      EXPECT_EQ(std::string(e.what()).rfind("--opacity: ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace lamina
