// lamina-mpi under a real mpirun: the IceT composite of N ranks equals the
// single-process image (issue 12), and a failing rank ends every rank.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "image/image.h"
#include "support/test_support.h"

namespace lamina {
namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Outcome {
  int exit_code = -1;
  std::string out, err;
};

// Runs a shell command line in a scratch folder, with a time limit so a
// hanging rank fails the test instead of stalling the suite.
Outcome run(const std::string& command_line) {
  static int counter = 0;
  const std::string dir = test::scratch_dir("mpi-run-" + std::to_string(counter++));
  const std::string command = "cd " + quoted(dir) + " && timeout 300 " + command_line + " > " +
                              quoted(dir + "/out.txt") + " 2> " + quoted(dir + "/err.txt");
  const int status = std::system(command.c_str());
  Outcome r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir + "/out.txt");
  r.err = read_text(dir + "/err.txt");
  return r;
}

// mpirun as root in CI, with more ranks than cores; -q keeps mpirun's own
// notices out of stderr, so what is left there is lamina-mpi's.
std::string mpirun(int ranks) {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + quoted(MPIEXEC) +
         " -q --oversubscribe --bind-to none -np " + std::to_string(ranks) + " ";
}

struct Scene {
  std::string volume;  // a file of ../shared/data
  std::string flags;   // view, mode and transfer function
};

struct Images {
  Image single, distributed;
};

// The same scene by `lamina render` in one process and by `lamina-mpi` on
// `ranks` ranks, both as float pictures (PFM, background black).
Images render_both(const std::string& volume, const std::string& flags, int ranks, const std::string& single_flags,
                   const std::string& distributed_flags) {
  const std::string dir = test::scratch_dir("mpi-images");
  const std::string common = quoted(volume) + " --width 96 --height 96 " + flags;
  const Outcome single = run(quoted(LAMINA_EXE) + " render " + common + " " + single_flags + " --out " +
                             quoted(dir + "/single.png") + " --out-float " + quoted(dir + "/single.pfm"));
  EXPECT_EQ(single.exit_code, 0) << single.err;
  const Outcome distributed =
      run(mpirun(ranks) + quoted(LAMINA_MPI_EXE) + " render " + common + " " + distributed_flags + " --out " +
          quoted(dir + "/mpi.png") + " --out-float " + quoted(dir + "/mpi.pfm"));
  EXPECT_EQ(distributed.exit_code, 0) << distributed.err;
  if (single.exit_code != 0 || distributed.exit_code != 0) return {};
  return {read_pfm(dir + "/single.pfm"), read_pfm(dir + "/mpi.pfm")};
}

double covered(const Image& image) {
  return double(std::count_if(image.pixels.begin(), image.pixels.end(),
                              [](const glm::vec4& p) { return p.x + p.y + p.z > 0.01f; })) /
         double(image.pixels.size());
}

// Exactness: early termination off on both sides (each rank could only
// terminate on its own opacity), empty-space skipping on for the ranks, so
// the images differ only by the float rounding of how samples are grouped.
TEST(MpiRender, CompositeEqualsTheSingleProcessImage) {
  LAMINA_REQUIRE_SHARED(head, "ct_head_vtk_headsq_64x64x93_i16.nrrd");
  LAMINA_REQUIRE_SHARED(engine, "ct_engine_256x256x128_u8.vti");
  const std::string engine_tf = test::source_dir() + "/examples/engine.json";
  struct Case {
    int ranks;
    std::string volume, flags;
  };
  const std::string axis = "--azimuth 0 --elevation 0", oblique = "--azimuth 30 --elevation 20",
                    perspective = "--azimuth 50 --elevation -15 --perspective",
                    inside = "--azimuth 20 --elevation 10 --perspective --zoom 6";
  const std::vector<Case> cases = {
      {1, head, "--tf ct-skin-bone " + oblique},
      {2, head, "--tf ct-skin-bone " + axis},
      {2, head, "--tf ct-skin-bone --shading " + inside},
      {3, head, "--tf ct-skin-bone --preintegrated " + oblique},
      {3, head, "--tf ct-skin-bone --mip " + perspective},
      {4, engine, "--tf " + engine_tf + " " + perspective},
      {4, head, "--tf ct-skin-bone --shading " + axis},
      {4, head, "--tf ct-skin-bone --mip " + inside},
      {7, head, "--tf ct-skin-bone " + inside},
      {7, head, "--tf ct-skin-bone --preintegrated " + perspective},
      {7, head, "--tf ct-skin-bone --shading " + oblique},
  };
  for (const Case& c : cases) {
    const Images images = render_both(c.volume, c.flags, c.ranks, "--no-skip", "--no-termination");
    ASSERT_GT(images.single.width, 0) << c.flags;
    EXPECT_GT(covered(images.single), 0.05) << c.flags;
    const ErrorMetrics e = compare_images(images.distributed, images.single, {.include_alpha = false});
    EXPECT_LE(e.rmse, 1e-6) << c.ranks << " ranks, " << c.flags;
    EXPECT_LE(e.max_abs, 1e-5) << c.ranks << " ranks, " << c.flags;
    std::cout << "  " << c.ranks << " ranks, " << c.flags.substr(c.flags.find(' ', 5) + 1) << ": RMSE " << e.rmse
              << ", max " << e.max_abs << "\n";
  }
}

// With early termination each rank stops where its own part is opaque,
// the single process where the whole ray so far is: both leave out at most
// 1/4096 of a channel.
TEST(MpiRender, EarlyTerminationStaysWithinItsBound) {
  LAMINA_REQUIRE_SHARED(head, "ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Images images = render_both(head, "--tf ct-skin-bone --azimuth 30 --elevation 20", 4, "", "");
  ASSERT_GT(images.single.width, 0);
  const ErrorMetrics e = compare_images(images.distributed, images.single, {.include_alpha = false});
  EXPECT_LE(e.max_abs, 1.0 / 4096 + 1e-5);
}

// A volume whose non-empty part is two bricks, on 7 ranks: most ranks own
// only transparent bricks or none at all, and the picture is unchanged.
TEST(MpiRender, TransparentRanksAndMoreRanksThanBricks) {
  const std::string dir = test::scratch_dir("mpi-sparse");
  const int nx = 40, ny = 16, nz = 8;
  std::vector<uint8_t> voxels(size_t(nx) * ny * nz, 0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 16; i < 32; ++i) voxels[size_t(i + nx * (j + ny * k))] = uint8_t(100 + 9 * ((i + j + k) % 16));
  std::ofstream(dir + "/sparse.raw", std::ios::binary).write(reinterpret_cast<const char*>(voxels.data()),
                                                             std::streamsize(voxels.size()));
  std::ofstream(dir + "/tf.json") << R"({"RGBPoints": [0,1,1,1, 255,1,0.5,0], "Points": [0,0,0.5,0, 99,0,0.5,0, 255,0.6,0.5,0]})";
  const std::string flags = "--raw-dims 40,16,8 --raw-type u8 --tf " + quoted(dir + "/tf.json") +
                            " --azimuth 35 --elevation 25";
  const Images images = render_both(dir + "/sparse.raw", flags, 7, "--no-skip", "--no-termination");
  ASSERT_GT(images.single.width, 0);
  EXPECT_GT(covered(images.single), 0.02);
  const ErrorMetrics e = compare_images(images.distributed, images.single, {.include_alpha = false});
  EXPECT_LE(e.max_abs, 1e-5);
}

// One rank cannot read its input (a truncated file given to rank 2 alone,
// through mpirun's MPMD syntax): every rank exits non-zero, rank 0 prints
// one line naming the rank and the file, and nobody waits forever.
TEST(MpiRender, AFailingRankEndsEveryRankWithOneLine) {
  LAMINA_REQUIRE_SHARED(head, "ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string dir = test::scratch_dir("mpi-fail");
  {
    std::ifstream in(head, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir + "/truncated.nrrd", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::string tail = " --width 64 --height 64 --out " + quoted(dir + "/x.png");
  const Outcome r = run(mpirun(2) + quoted(LAMINA_MPI_EXE) + " render " + quoted(head) + tail + " : -np 1 " +
                        quoted(LAMINA_MPI_EXE) + " render " + quoted(dir + "/truncated.nrrd") + tail);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("rank 2: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated.nrrd: "), std::string::npos) << r.err;
}

TEST(MpiRender, UsageErrorsAreOneLine) {
  const Outcome r = run(mpirun(2) + quoted(LAMINA_MPI_EXE) + " render phantom:blob --width 0");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
}  // namespace lamina
