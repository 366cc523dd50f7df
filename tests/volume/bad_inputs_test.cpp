// The malformed-file corpus (tests/data/bad, written by make_bad_inputs.py):
// every file is refused with a one-line bad-input error that starts with its
// path and names the problem listed for it in manifest.tsv.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

// Raw files carry their parameters in the name: NAME__4x4x4_u16.raw.
std::optional<RawParams> raw_params(const std::string& name) {
  const size_t mark = name.rfind("__");
  if (mark == std::string::npos || !name.ends_with(".raw")) return std::nullopt;
  const std::string spec = name.substr(mark + 2, name.size() - 4 - (mark + 2));  // "4x4x4_u16"
  RawParams p;
  char type[16] = {};
  if (std::sscanf(spec.c_str(), "%dx%dx%d_%15s", &p.dims.x, &p.dims.y, &p.dims.z, type) != 4) return std::nullopt;
  p.type = parse_voxel_type(type, "raw type");
  return p;
}

TEST(BadInputs, ManifestCoversTheCorpus) {
  const std::map<std::string, std::string> expected = test::read_bad_inputs_manifest();
  ASSERT_GE(expected.size(), 80u) << "manifest.tsv missing or short in " << test::bad_inputs_dir();
  for (const auto& entry : fs::directory_iterator(test::bad_inputs_dir())) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("tf_") || name.ends_with(".py") || name.ends_with(".tsv") || name.ends_with(".data")) continue;
    EXPECT_TRUE(expected.count(name)) << name << " is not in manifest.tsv";
  }
}

TEST(BadInputs, EveryFileIsRejectedWithItsProblem) {
  const std::map<std::string, std::string> expected = test::read_bad_inputs_manifest();
  ASSERT_FALSE(expected.empty());
  for (const auto& [name, problem] : expected) {
    const std::string path = test::bad_inputs_dir() + "/" + name;
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(path)) << "regenerate with tests/data/bad/make_bad_inputs.py";
    try {
      const Volume v = read_volume(path, raw_params(name));
      ADD_FAILURE() << "accepted: " << v.dims.x << "x" << v.dims.y << "x" << v.dims.z;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.kind, ErrorKind::bad_input) << message;
      EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      EXPECT_NE(message.find(problem), std::string::npos) << message << "\n  expected: " << problem;
    }
  }
}

}  // namespace
}  // namespace lamina
