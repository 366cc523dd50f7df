// Helpers shared by every test executable.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace lamina::test {

// The repository's test volumes: data/ under the project root.
std::string data_dir();
// Path of a file of data/; throws (so the test fails, never skips) when the
// repository's file is missing.
std::string data_file(const std::string& name);
// The project's source root (tests run from there).
std::string source_dir();
// A fresh, empty scratch directory for this test, private to this process:
// a folder of $TMPDIR/lamina-test-PID, removed when the process exits
// (LAMINA_KEEP_TEST_FILES=1 keeps it, to look at what a test wrote).
std::string scratch_dir(const std::string& name);
// A scratch_dir removed as soon as the value goes, not at the process's exit
// (LAMINA_KEEP_TEST_FILES=1 keeps it as well): for tests that write much.
struct ScratchFolder {
  std::string dir;
  explicit ScratchFolder(const std::string& name) : dir(scratch_dir(name)) {}
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
};

// The bad files (tests/data/bad) and what each must be refused with, from
// its manifest.tsv: file name -> the words its one-line error must hold.
std::string bad_inputs_dir();
std::map<std::string, std::string> read_bad_inputs_manifest();

// The kind of lamina::Error that `f` throws, as an int (0: none), and its message.
int error_kind(const std::function<void()>& f, std::string* message = nullptr);

// The text of a file ("" when it cannot be read).
std::string read_text(const std::string& path);
// The little-endian doubles a file holds (what the writer scripts give as expected values).
std::vector<double> read_doubles(const std::string& path);
// `text` as one shell word.
std::string shell_quote(const std::string& text);

// Runs the Python `script` (/usr/bin/python3, 60 s at most) with `path` as
// its argument, for a file a real tool writes (zarr-python, h5py): `path`,
// or "" when the script exits 77 (its module is absent: the caller skips);
// any other failure is a test failure showing its output (kept in `dir`).
std::string write_with_python(const std::string& script, const std::string& path, const std::string& dir);

// What a command line did: its exit code (-1 when it did not exit, e.g.
// killed by a signal) and what it wrote to stdout and stderr.
struct CommandOutcome {
  int exit_code = -1;
  std::string out;
  std::string err;
  int err_lines() const;
};
// Runs `command_line` through the shell in `cwd` (default: a fresh scratch
// folder), capturing stdout and stderr in files. With time_limit_s > 0 the
// command is killed past it (timeout(1)), so a hang fails the test instead
// of stalling the suite.
CommandOutcome run_command(const std::string& command_line, const std::string& cwd = "", int time_limit_s = 0);

}  // namespace lamina::test
