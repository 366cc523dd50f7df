// `lamina render --iso` as a user meets it: the surface alone and inside the
// volume, its JSON report, and bad isovalues and modes refused in one line
// (1: an isovalue outside the data, 2: a flag the mode cannot take).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "lamina/image/image.h"
#include "support/test_support.h"

namespace lamina {
namespace {

test::CommandOutcome lamina(const std::string& args, const std::string& cwd = "") {
  return test::run_command(test::shell_quote(LAMINA_EXE) + " " + args, cwd);
}

TEST(CliIso, TheSurfaceAloneAndInsideTheVolume) {
  const std::string cwd = test::scratch_dir("cli-iso");
  const test::CommandOutcome alone =
      lamina("render phantom:blob --iso 0.5 --mode surface --json --width 64 --height 64 --out alone.png", cwd);
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  const nlohmann::json j = nlohmann::json::parse(alone.out);
  EXPECT_EQ(j.at("mode"), "surface");
  EXPECT_EQ(j.at("iso"), nlohmann::json::array({0.5}));
  EXPECT_GT(j.at("surface").at("triangles").get<int>(), 100);
  EXPECT_GT(j.at("surface").at("vertices").get<int>(), 50);
  EXPECT_GT(j.at("covered_fraction").get<double>(), 0.01);
  for (const char* mode : {"slice3d", "slice2d", "reference"}) {
    SCOPED_TRACE(mode);
    const test::CommandOutcome inside =
        lamina(std::string("render phantom:blob --iso 0.5 --iso-color 0.2,0.8,0.3 --width 48 --height 48 --mode ") +
                   mode + " --out inside.png",
               cwd);
    EXPECT_EQ(inside.exit_code, 0) << inside.err;
    EXPECT_TRUE(inside.err.empty()) << inside.err;
    // The green surface shows in the middle of the picture.
    const glm::vec4 centre = read_png(cwd + "/inside.png").at(24, 24);
    EXPECT_GT(centre.y, centre.x) << mode;
  }
}

TEST(CliIso, BadIsovaluesAndModesAreOneLine) {
  const test::CommandOutcome outside = lamina("render phantom:blob --iso 7 --out x.png");
  EXPECT_EQ(outside.exit_code, 1) << outside.err;
  EXPECT_EQ(outside.err_lines(), 1) << outside.err;
  EXPECT_NE(outside.err.find("outside the data range"), std::string::npos) << outside.err;
  for (const char* args : {"--iso 0.5 --mode splat", "--iso 0.5 --mode shear-warp", "--iso 0.5 --mip",
                           "--mode surface", "--iso abc", "--iso 0.5 --iso-color 2,0,0"}) {
    SCOPED_TRACE(args);
    const test::CommandOutcome r = lamina(std::string("render phantom:blob --out x.png ") + args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
  }
}

}  // namespace
}  // namespace lamina
