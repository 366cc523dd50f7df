// `lamina render`'s progress line: shown on a terminal (a pseudo-terminal
// made by util-linux `script`), updated in place with "\r" and ended with a
// newline per phase, from 0% to 100% without going back; absent with
// --json, in a pipe, and for phases shorter than the delay.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace lamina {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A 64^3 u8 raw volume: a reading phase, brick ranges and an upload.
std::string write_volume(const std::string& dir) {
  const std::string path = dir + "/ramp.raw";
  std::ofstream out(path, std::ios::binary);
  for (int n = 0; n < 64 * 64 * 64; ++n) out.put(char(n % 251));
  return path;
}

struct Outcome {
  int exit_code = -1;
  std::string out;  // on a terminal: stdout and stderr as one stream
  std::string err;  // in a pipe: stderr alone
};

std::string render_args(const std::string& dir, const std::string& extra) {
  return std::string(LAMINA_EXE) + " render " + write_volume(dir) + " --raw-dims 64,64,64 --raw-type u8 --width 32 " +
         "--height 32 --out " + dir + "/out.png" + extra;
}

Outcome run_in_terminal(const std::string& name, const std::string& extra, const char* delay_ms = "0") {
  const std::string dir = test::scratch_dir(name);
  const std::string command = "LAMINA_PROGRESS_DELAY_MS=" + std::string(delay_ms) + " script -qec '" +
                              render_args(dir, extra) + "' /dev/null > " + dir + "/tty.txt 2>&1 < /dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(dir + "/tty.txt"), ""};
}

bool have_script() { return std::system("command -v script > /dev/null 2>&1") == 0; }

TEST(ProgressLine, OnATerminalEachLongPhaseCountsToOneHundredInPlace) {
  if (!have_script()) GTEST_SKIP() << "util-linux script is absent; cannot make a pseudo-terminal";
  const Outcome r = run_in_terminal("progress-tty", "");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // The pty turns "\n" into "\r\n"; each update starts with "\r".
  const std::regex update("\\rlamina: ([a-z ]+) ([0-9]+)%");
  std::vector<std::string> phases;
  int last = -1;
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), update); it != std::sregex_iterator(); ++it) {
    const std::string phase = (*it)[1];
    const int percent = std::stoi((*it)[2]);
    if (phases.empty() || phases.back() != phase) {
      EXPECT_EQ(last, phases.empty() ? -1 : 100) << "the previous phase ended below 100%";
      EXPECT_EQ(percent, 0) << phase;
      phases.push_back(phase);
    } else {
      EXPECT_GT(percent, last) << phase;
    }
    last = percent;
    // 100% ends the line (the pty writes the newline as "\r\n").
    if (percent == 100) {
      EXPECT_EQ(r.out.substr(size_t(it->position() + it->length()), 2), "\r\n") << phase;
    }
  }
  EXPECT_EQ(last, 100);
  EXPECT_EQ(phases, (std::vector<std::string>{"reading", "brick ranges", "uploading"}));
}

TEST(ProgressLine, QuietWithJsonAndForPhasesShorterThanTheDelay) {
  if (!have_script()) GTEST_SKIP() << "util-linux script is absent; cannot make a pseudo-terminal";
  const Outcome json = run_in_terminal("progress-json", " --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  EXPECT_EQ(json.out.find("lamina: "), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"mode\":\"slice3d\""), std::string::npos);
  // The default delay (1 s) outlasts every phase of this small volume.
  const Outcome quick = run_in_terminal("progress-quick", "", "1000");
  ASSERT_EQ(quick.exit_code, 0);
  EXPECT_EQ(quick.out.find("lamina: "), std::string::npos) << quick.out;
}

TEST(ProgressLine, QuietWhenStderrIsAPipe) {
  const std::string dir = test::scratch_dir("progress-pipe");
  const std::string command =
      "LAMINA_PROGRESS_DELAY_MS=0 " + render_args(dir, "") + " 2>&1 > " + dir + "/out.txt | cat > " + dir + "/err.txt";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_EQ(read_text(dir + "/err.txt"), "");
  EXPECT_EQ(read_text(dir + "/out.txt"), dir + "/out.png\n");
}

}  // namespace
}  // namespace lamina
