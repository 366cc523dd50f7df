// Every malformed transfer function in tests/data/bad/tf_*.json is refused
// with a bad-input error whose one-line message starts with the path.
#include <gtest/gtest.h>

#include <filesystem>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> bad_tf_files() {
  std::vector<std::string> files;
  const fs::path dir = fs::path(test::source_dir()) / "tests" / "data" / "bad";
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("tf_", 0) == 0 && entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(BadTransferFunctions, EachIsABadInputErrorNamingTheFile) {
  const std::vector<std::string> files = bad_tf_files();
  // The corpus: truncated, not JSON, NaN, Infinity, overflow, unsorted, odd
  // lengths, out-of-range values, empty lists and files, wrong types, ...
  ASSERT_GE(files.size(), 20u);
  for (const std::string& path : files) {
    try {
      load_transfer_function(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.kind, ErrorKind::bad_input) << message;
      EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
      EXPECT_GT(message.size(), path.size() + 2) << "no problem stated for " << path;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      std::cout << "  " << message.substr(message.rfind('/') + 1) << "\n";
    }
  }
}

TEST(BadTransferFunctions, ProblemsAreNamed) {
  // A few messages checked for what they say, not just that they exist.
  auto problem = [](const std::string& json) {
    try {
      parse_transfer_function(json, "t.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(problem(R"({"RGBPoints": [0,0,0,0, 9,1,1,1], "Points": [0,0,0.5,0, 5,1,0.5,0, 2,1,0.5,0]})")
                .find("not sorted"), std::string::npos);
  EXPECT_NE(problem(R"({"RGBPoints": [0,0,0,0, 9,1,1,1], "Points": [0,0,0.5,0, 9,1,0.5]})")
                .find("multiple of 4"), std::string::npos);
  EXPECT_NE(problem(R"({"RGBPoints": [0,0,0,0, 9,1,1,1], "Points": [0,0,0.5,0, 9,1.01,0.5,0]})")
                .find("outside [0, 1]"), std::string::npos);
  EXPECT_NE(problem(R"({"RGBPoints": [0,0,0,0, 9,1,1,1], "Points": [0,0,0.5,0, 9,NaN,0.5,0]})")
                .find("not valid JSON"), std::string::npos);
  EXPECT_NE(problem(R"({"Points": [0,0,0.5,0, 9,1,0.5,0]})").find("no \"RGBPoints\""), std::string::npos);
  EXPECT_NE(problem(R"({"IndexedColors": [1,0,0], "Annotations": ["x", "a"]})").find("'x' is not a number"),
            std::string::npos);
  // A colour map without opacity is a preset ParaView ships, not an error.
  EXPECT_EQ(problem(R"({"RGBPoints": [0,0,0,0, 9,1,1,1]})"), "accepted");
  // Equal x is a discontinuity, not an error.
  EXPECT_EQ(problem(R"({"RGBPoints": [0,0,0,0, 9,1,1,1], "Points": [0,0,0.5,0, 5,0,0.5,0, 5,1,0.5,0]})"),
            "accepted");
}

TEST(BadTransferFunctions, ColorSpaceWithANewlineIsQuotedOnOneLine) {
  // Found by fuzz_transfer_function after 370 k executions; the seed
  // is tests/fuzz/corpus/transfer_function/colorspace_newline.json.
  try {
    parse_transfer_function("{\"ColorSpace\": \"L\\nb\", \"RGBPoints\": [0,0,0,0, 1,1,1,1]}", "t.json");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "t.json: unsupported \"ColorSpace\" 'L\\nb' (RGB, HSV, Lab, Diverging, Step or CIELAB)");
  }
}

}  // namespace
}  // namespace lamina
