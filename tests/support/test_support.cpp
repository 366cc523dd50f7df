#include "support/test_support.h"

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

namespace lamina::test {

std::string source_dir() {
  const char* dir = std::getenv("LAMINA_SOURCE_DIR");
  return dir ? dir : fs::current_path().string();
}

std::string shared_data_dir() {
  const fs::path dir = fs::path(source_dir()) / ".." / "shared" / "data";
  return fs::is_directory(dir) ? fs::weakly_canonical(dir).string() : "";
}

std::string shared_data(const std::string& name) {
  const std::string dir = shared_data_dir();
  if (dir.empty()) return "";
  const fs::path path = fs::path(dir) / name;
  return fs::exists(path) ? path.string() : "";
}

std::string scratch_dir(const std::string& name) {
  // ctest runs tests in parallel processes: the pid keeps their folders apart.
  const fs::path dir = fs::temp_directory_path() / ("lamina-test-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace lamina::test
