#include "support/test_support.h"

#include "lamina/common/error.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

namespace lamina::test {

std::string source_dir() {
  const char* dir = std::getenv("LAMINA_SOURCE_DIR");
  return dir ? dir : fs::current_path().string();
}

std::string data_dir() { return (fs::path(source_dir()) / "data").string(); }

std::string data_file(const std::string& name) {
  const fs::path path = fs::path(data_dir()) / name;
  if (!fs::exists(path)) throw std::runtime_error(path.string() + " is missing: the repository's test data (data/README.md)");
  return path.string();
}

namespace {

bool keep_test_files() {
  const char* keep = std::getenv("LAMINA_KEEP_TEST_FILES");
  return keep && std::string(keep) == "1";
}

// This process's scratch root. ctest runs tests in parallel processes: the
// pid keeps their folders apart; the root goes when the process exits.
struct ScratchRoot {
  fs::path path = fs::temp_directory_path() / ("lamina-test-" + std::to_string(getpid()));
  ~ScratchRoot() {
    if (keep_test_files()) return;
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

const fs::path& scratch_root() {
  static const ScratchRoot root;
  return root.path;
}

}  // namespace

std::string scratch_dir(const std::string& name) {
  const fs::path dir = scratch_root() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

ScratchFolder::~ScratchFolder() {
  if (keep_test_files()) return;
  std::error_code ignored;
  fs::remove_all(dir, ignored);
}

std::string bad_inputs_dir() { return source_dir() + "/tests/data/bad"; }

std::map<std::string, std::string> read_bad_inputs_manifest() {
  std::map<std::string, std::string> expected;
  std::ifstream in(bad_inputs_dir() + "/manifest.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) expected[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return expected;
}

int error_kind(const std::function<void()>& f, std::string* message) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.what();
    return int(e.kind);
  }
  return 0;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<double> read_doubles(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<double> values;
  double v;
  while (in.read(reinterpret_cast<char*>(&v), sizeof v)) values.push_back(v);
  return values;
}

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string write_with_python(const std::string& script, const std::string& path, const std::string& dir) {
  const std::string log = dir + "/writer.log";
  const int status = std::system(("timeout 60 /usr/bin/python3 -c " + shell_quote(script) + " " + shell_quote(path) +
                                  " > " + shell_quote(log) + " 2>&1").c_str());
  if (WIFEXITED(status) && WEXITSTATUS(status) == 77) return "";
  EXPECT_EQ(status, 0) << read_text(log);
  return path;
}

int CommandOutcome::err_lines() const { return int(std::count(err.begin(), err.end(), '\n')); }

CommandOutcome run_command(const std::string& command_line, const std::string& cwd, int time_limit_s) {
  static int counter = 0;
  const std::string dir = scratch_dir("run-" + std::to_string(counter++));
  const std::string limit = time_limit_s > 0 ? "timeout " + std::to_string(time_limit_s) + " " : "";
  const std::string command = "cd " + shell_quote(cwd.empty() ? dir : cwd) + " && " + limit + command_line + " > " +
                              shell_quote(dir + "/out.txt") + " 2> " + shell_quote(dir + "/err.txt");
  const int status = std::system(command.c_str());
  CommandOutcome r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir + "/out.txt");
  r.err = read_text(dir + "/err.txt");
  return r;
}

}  // namespace lamina::test
