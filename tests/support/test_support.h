// Helpers shared by every test executable.
#pragma once

#include <string>

namespace lamina::test {

// ../shared/data seen from the project root, or "" when it is absent.
std::string shared_data_dir();
// Path of a file in the shared data, or "" (the caller skips with a message).
std::string shared_data(const std::string& name);
// The project's source root (tests run from there).
std::string source_dir();
// A fresh, empty scratch directory for this test, private to this process.
std::string scratch_dir(const std::string& name);

}  // namespace lamina::test

// Skips the current test with a clear message when a shared file is absent.
#define LAMINA_REQUIRE_SHARED(var, name)                                                      \
  const std::string var = ::lamina::test::shared_data(name);                                  \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" << (name) << " is absent; skipping"
