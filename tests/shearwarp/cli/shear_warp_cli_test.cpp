// `lamina render --mode shear-warp` as users run it: a picture without GL,
// and one line and a non-zero exit for what it cannot do.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_support.h"

namespace lamina {
namespace {

test::CommandOutcome lamina(const std::string& args) {
  return test::run_command(test::shell_quote(LAMINA_EXE) + " " + args, "", 120);
}

TEST(ShearWarpCli, RendersWithoutAContext) {
  const std::string dir = test::scratch_dir("shear_warp_cli");
  const std::string out = dir + "/blob.png";
  const auto r = lamina("render phantom:blob --mode shear-warp --width 64 --height 48 --azimuth 30 --shading --json "
                        "--out " + test::shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["mode"], "shear-warp");
  EXPECT_EQ(report["backend"], "cpu");
  EXPECT_GT(report["covered_fraction"].get<double>(), 0.1);
  EXPECT_TRUE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

TEST(ShearWarpCli, RefusesWhatItCannotDoInOneLine) {
  const std::string dir = test::scratch_dir("shear_warp_cli_bad");
  const std::string out = " --out " + test::shell_quote(dir + "/x.png");
  struct Case {
    const char* args;
    const char* says;
  } cases[] = {{"--perspective --zoom 20", "the eye is inside the volume's box"},
               {"--memory 1", "--memory"},
               {"--preintegrated", "preintegrated"}};
  for (const Case& c : cases) {
    const auto r = lamina(std::string("render phantom:blob --mode shear-warp --width 32 --height 32 ") + c.args + out);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_EQ(r.err_lines(), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lamina
