// `lamina convert` and the chunked formats on the command line: the output
// read back by zarr-python equals the input and follows OME-Zarr 0.4
// (check_convert.py); `lamina info` on OME-Zarr and HDF5 with --level,
// --channel and --time; bad chunked files are one line and exit 1.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

// Runs `command` with its output in `dir`/log; the exit status and the log.
std::pair<int, std::string> run(const std::string& command, const std::string& dir) {
  const std::string log = dir + "/command.log";
  const int status = std::system(("timeout 300 " + command + " > " + log + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, test::read_text(log)};
}

bool have_zarr() { return std::system("/usr/bin/python3 -c 'import zarr, h5py' 2>/dev/null") == 0; }

TEST(Convert, OutputReadByZarrPythonEqualsTheInputAndFollowsOmeZarr) {
  if (!have_zarr()) GTEST_SKIP() << "zarr-python or h5py is absent (Debian python3-zarr, python3-h5py)";
  const test::ScratchFolder scratch("convert");
  const auto [status, log] = run("/usr/bin/python3 " + test::source_dir() + "/tests/cli/check_convert.py " +
                                     test::shell_quote(LAMINA_EXE) + " " + scratch.dir,
                                 scratch.dir);
  EXPECT_EQ(status, 0) << log;
}

TEST(Convert, InfoReadsTheLevelChannelAndTimeAsked) {
  if (!have_zarr()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  const test::ScratchFolder scratch("convert_info");
  const std::string path = scratch.dir + "/image.zarr";
  // t c z y x = 2 3 8 6 4, values t * 100 + c * 10 + (z == 1): each t and c told apart.
  const std::string script =
      "import sys, numpy as np, zarr\n"
      "v = np.zeros((2, 3, 8, 6, 4), 'u2')\n"
      "for t in range(2):\n for c in range(3):\n  v[t, c] = t * 100 + c * 10\n  v[t, c, 1] += 1\n"
      "g = zarr.open_group(sys.argv[1], mode='w')\n"
      "g.create_dataset('0', data=v, chunks=(1, 1, 4, 4, 4))\n"
      "g.create_dataset('1', data=v[:, :, ::2, ::2, ::2], chunks=(1, 1, 4, 4, 4))\n"
      "g.attrs['multiscales'] = [{'version': '0.4', 'axes': [{'name': 't', 'type': 'time'}, {'name': 'c', 'type': "
      "'channel'}] + [{'name': a, 'type': 'space', 'unit': 'micrometer'} for a in 'zyx'], 'datasets': [{'path': "
      "str(n), 'coordinateTransformations': [{'type': 'scale', 'scale': [1, 1, 2.0 * 2**n, 0.5 * 2**n, 0.5 * 2**n]}]} "
      "for n in range(2)]}]\n";
  ASSERT_EQ(run("/usr/bin/python3 -c " + test::shell_quote(script) + " " + path, scratch.dir).first, 0);
  const std::string lamina = test::shell_quote(LAMINA_EXE);
  auto [status, out] = run(lamina + " info " + path + " --time 1 --channel 2 --json", scratch.dir);
  ASSERT_EQ(status, 0) << out;
  nlohmann::json info = nlohmann::json::parse(out);
  EXPECT_EQ(info["dims"], nlohmann::json({4, 6, 8}));
  EXPECT_EQ(info["spacing"], nlohmann::json({0.5, 0.5, 2.0}));
  EXPECT_EQ(info["stored_range"], nlohmann::json({120.0, 121.0}));
  std::tie(status, out) = run(lamina + " info " + path + " --level 1 --json", scratch.dir);
  ASSERT_EQ(status, 0) << out;
  info = nlohmann::json::parse(out);
  EXPECT_EQ(info["dims"], nlohmann::json({2, 3, 4}));
  EXPECT_EQ(info["stored_range"], nlohmann::json({0.0, 0.0}));  // t 0, c 0, the planes z = 0, 2, 4, 6
  // Past the data: one line, exit 1.
  for (const char* flags : {" --channel 3", " --time 2", " --level 2"}) {
    std::tie(status, out) = run(lamina + " info " + path + flags, scratch.dir);
    EXPECT_EQ(status, 1) << flags << ": " << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_NE(out.find("image.zarr"), std::string::npos) << out;
  }
  // A damaged chunk: one line naming the file, exit 1.
  fs::resize_file(path + "/0/0.0.0.0.0", 7);
  std::tie(status, out) = run(lamina + " render " + path + " --out " + scratch.dir + "/x.png", scratch.dir);
  EXPECT_EQ(status, 1) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("0.0.0.0.0"), std::string::npos) << out;
}

// `lamina render` of an OME-Zarr beyond the texture budget (--gpu-memory 1,
// the tooth's 1.5 MiB): the volume stays in its chunks and the pages are
// filled from them (--json's "chunks": each of the 72 chunks decoded once);
// shear-warp, which holds the volume, reads it whole. A far view reads the pyramid's lower level ("level": 1) unless --level says.
TEST(Convert, RenderPagesAChunkedFileFromItsChunksAndAFarViewReadsTheLowerLevel) {
  const test::ScratchFolder scratch("render_chunked");
  const std::string lamina = test::shell_quote(LAMINA_EXE), zarr = scratch.dir + "/tooth.zarr";
  ASSERT_EQ(run(lamina + " convert " + test::data_file("ct_tooth_103x94x161_u8.nrrd") + " " + zarr +
                    " --chunk 32 --levels 2",
                scratch.dir)
                .first,
            0);
  const std::string common = " --tf ct-bone --width 256 --height 256 --json";  // a pixel under a voxel
  auto [status, out] = run(lamina + " render " + zarr + common + " --gpu-memory 1 --out " + scratch.dir + "/a.png", scratch.dir);
  ASSERT_EQ(status, 0) << out;
  nlohmann::json report = nlohmann::json::parse(out.substr(out.find('{')));
  ASSERT_TRUE(report.contains("chunks")) << out;
  EXPECT_EQ(report["chunks"]["count"], 4 * 3 * 6);
  EXPECT_EQ(report["chunks"]["decoded"], 4 * 3 * 6);  // the cache holds them all: each decoded once
  EXPECT_GT(report["work"]["pages_uploaded"].get<int>(), 0);
  EXPECT_EQ(report["level"], 0);
  std::tie(status, out) = run(lamina + " render " + zarr + common + " --mode shear-warp --out " + scratch.dir + "/c.png",
                              scratch.dir);
  ASSERT_EQ(status, 0) << out;
  EXPECT_FALSE(nlohmann::json::parse(out.substr(out.find('{'))).contains("chunks")) << "read whole for shear-warp";
  std::tie(status, out) = run(lamina + " render " + zarr + common + " --zoom 0.1 --out " + scratch.dir + "/far.png", scratch.dir);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out.substr(out.find('{')))["level"], 1) << out;
  std::tie(status, out) =
      run(lamina + " render " + zarr + common + " --zoom 0.1 --level 0 --out " + scratch.dir + "/far0.png", scratch.dir);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out.substr(out.find('{')))["level"], 0) << out;
}

}  // namespace
}  // namespace lamina
