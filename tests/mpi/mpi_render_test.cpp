// lamina-mpi under a real mpirun: the IceT composite of N ranks equals the
// single-process image, and a failing rank ends every rank.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lamina/image/image.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

const auto quoted = test::shell_quote;
using Outcome = test::CommandOutcome;

// A time limit, so a hanging rank fails the test instead of stalling the suite.
Outcome run(const std::string& command_line) { return test::run_command(command_line, "", 300); }

// mpirun as root in CI, with more ranks than cores; -q keeps mpirun's own
// notices out of stderr, so what is left there is lamina-mpi's.
std::string mpirun(int ranks) {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + quoted(MPIEXEC) +
         " -q --oversubscribe --bind-to none -np " + std::to_string(ranks) + " ";
}

struct Scene {
  std::string volume;  // a file of data/
  std::string flags;   // view, mode and transfer function
};

struct Images {
  Image single, distributed;
  nlohmann::json report;  // lamina-mpi's --json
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
      run(mpirun(ranks) + quoted(LAMINA_MPI_EXE) + " render " + common + " " + distributed_flags + " --json --out " +
          quoted(dir + "/mpi.png") + " --out-float " + quoted(dir + "/mpi.pfm"));
  EXPECT_EQ(distributed.exit_code, 0) << distributed.err;
  if (single.exit_code != 0 || distributed.exit_code != 0) return {};
  return {read_pfm(dir + "/single.pfm"), read_pfm(dir + "/mpi.pfm"), nlohmann::json::parse(distributed.out)};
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
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string engine = test::data_file("ct_engine_256x256x128_u8.vti");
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
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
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
  // Each rank's texture holds its box and ghosts, not the volume.
  const int64_t volume_bytes = images.report.at("volume_bytes");
  for (const nlohmann::json& r : images.report.at("per_rank")) {
    // Less than the whole volume's texture, 8-bit data held as floats
    // (TexelFormat) where the part's sides are also padded to powers of
    // two: at most 2x its box per side, 4 bytes a texel.
    EXPECT_LT(r.at("texture_bytes").get<int64_t>(), 4 * volume_bytes) << r.dump();
    EXPECT_LE(r.at("texture_bytes").get<int64_t>(), 4 * 8 * r.at("box_bytes").get<int64_t>()) << r.dump();
    EXPECT_LT(r.at("box_bytes").get<int64_t>(), volume_bytes / 2) << r.dump();
  }

  // The non-empty block alone is 2 x 1 x 1 bricks: 5 of 7 ranks get none,
  // read nothing for their box and hold no texture.
  std::vector<uint8_t> block;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 16; i < 32; ++i) block.push_back(voxels[size_t(i + nx * (j + ny * k))]);
  std::ofstream(dir + "/block.raw", std::ios::binary).write(reinterpret_cast<const char*>(block.data()),
                                                            std::streamsize(block.size()));
  const std::string block_flags = "--raw-dims 16,8,8 --raw-type u8 --tf " + quoted(dir + "/tf.json") +
                                  " --azimuth 35 --elevation 25";
  const Images few = render_both(dir + "/block.raw", block_flags, 7, "--no-skip", "--no-termination");
  ASSERT_GT(few.single.width, 0);
  EXPECT_GT(covered(few.single), 0.02);
  EXPECT_LE(compare_images(few.distributed, few.single, {.include_alpha = false}).max_abs, 1e-5);
  int without = 0;
  for (const nlohmann::json& r : few.report.at("per_rank"))
    if (r.at("bricks") == 0) {
      ++without;
      EXPECT_EQ(r.at("texture_bytes"), 0) << r.dump();
      EXPECT_EQ(r.at("box_bytes"), 0) << r.dump();
    }
  EXPECT_EQ(without, 5);
}

// The head as a .pvti of 4 x 4 x 12 piece files (raw appended data), as
// VTK's parallel writers leave a large volume: lamina-mpi reads each rank's
// regions from the pieces they overlap only.
std::string write_head_pvti(const std::string& head, const std::string& dir) {
  const Volume v = read_volume(head);
  const glm::ivec3 cuts(4, 4, 12);
  std::ostringstream pieces;
  for (int c = 0; c < cuts.z; ++c)
    for (int b = 0; b < cuts.y; ++b)
      for (int a = 0; a < cuts.x; ++a) {
        const glm::ivec3 at(a, b, c), lo = at * v.dims / cuts, hi = (at + 1) * v.dims / cuts;
        const std::string extent = std::to_string(lo.x) + " " + std::to_string(hi.x - 1) + " " + std::to_string(lo.y) +
                                   " " + std::to_string(hi.y - 1) + " " + std::to_string(lo.z) + " " +
                                   std::to_string(hi.z - 1);
        const std::string name = "piece_" + std::to_string(a) + "_" + std::to_string(b) + "_" + std::to_string(c) + ".vti";
        std::string data;
        for (int k = lo.z; k < hi.z; ++k)
          for (int j = lo.y; j < hi.y; ++j)
            data.append(reinterpret_cast<const char*>(v.voxels.data()) + v.index(lo.x, j, k) * 2, size_t(hi.x - lo.x) * 2);
        const uint64_t size = data.size();
        std::ofstream out(dir + "/" + name, std::ios::binary);
        out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
               "header_type=\"UInt64\">\n<ImageData WholeExtent=\"" << extent << "\" Origin=\"0 0 0\" Spacing=\""
            << v.spacing.x << " " << v.spacing.y << " " << v.spacing.z << "\">\n<Piece Extent=\"" << extent
            << "\">\n<PointData Scalars=\"ct\"><DataArray type=\"Int16\" Name=\"ct\" format=\"appended\" "
               "offset=\"0\"/></PointData>\n</Piece>\n</ImageData>\n<AppendedData encoding=\"raw\">_";
        out.write(reinterpret_cast<const char*>(&size), sizeof size);
        out << data << "\n</AppendedData>\n</VTKFile>\n";
        pieces << "<Piece Extent=\"" << extent << "\" Source=\"" << name << "\"/>\n";
      }
  const std::string path = dir + "/head.pvti";
  std::ofstream(path) << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"1.0\" "
                         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PImageData WholeExtent=\"0 "
                      << v.dims.x - 1 << " 0 " << v.dims.y - 1 << " 0 " << v.dims.z - 1
                      << "\" GhostLevel=\"0\" Origin=\"0 0 0\" Spacing=\"" << v.spacing.x << " " << v.spacing.y << " "
                      << v.spacing.z << "\">\n<PPointData Scalars=\"ct\"><PDataArray type=\"Int16\" Name=\"ct\"/>"
                         "</PPointData>\n" << pieces.str() << "</PImageData>\n</VTKFile>\n";
  return path;
}

// The shaded head on 4 ranks against one process, and each rank's reading
// report: what it read is its range share plus its box, each under the given
// fraction of `whole` bytes. Returns the per-rank reports.
nlohmann::json render_head_reading_parts(const std::string& volume, const std::string& reading, int64_t whole,
                                         double range_fraction, double box_fraction) {
  const Images images = render_both(volume, "--tf ct-skin-bone --shading --azimuth 30 --elevation 20", 4, "--no-skip",
                                    "--no-termination");
  EXPECT_GT(images.single.width, 0);
  if (images.single.width == 0) return nlohmann::json::array();
  EXPECT_GT(covered(images.single), 0.05);
  const ErrorMetrics e = compare_images(images.distributed, images.single, {.include_alpha = false});
  EXPECT_LE(e.rmse, 1e-6);
  EXPECT_LE(e.max_abs, 1e-5);
  EXPECT_EQ(images.report.at("reading"), reading);
  for (const nlohmann::json& r : images.report.at("per_rank")) {
    const int64_t range = r.at("range_bytes"), box = r.at("box_bytes"), read = r.at("bytes_read");
    EXPECT_EQ(read, range + box) << r.dump();
    EXPECT_LT(double(range), double(whole) * range_fraction) << r.dump();
    EXPECT_LT(double(box), double(whole) * box_fraction) << r.dump();
    EXPECT_GT(box, 0) << r.dump();
  }
  return images.report.at("per_rank");
}

TEST(MpiRender, RanksReadOnlyTheirPiecesOfAPvti) {
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string dir = test::scratch_dir("mpi-pvti");
  const std::string pvti = write_head_pvti(head, dir);
  int64_t piece_bytes = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir))
    if (f.path().extension() == ".vti") piece_bytes += int64_t(f.file_size());
  // About a quarter of the pieces for the range pass; the box and the pieces its ghosts reach.
  int64_t range_total = 0;
  for (const nlohmann::json& r : render_head_reading_parts(pvti, "pieces", piece_bytes, 0.3, 0.6))
    range_total += int64_t(r.at("range_bytes"));
  // The range pass reads every piece once, and rank 0 the piece holding sample 0 for the geometry.
  EXPECT_GE(range_total, piece_bytes);
  EXPECT_LT(range_total, piece_bytes * 11 / 10);
}

// An uncompressed file is mapped on every rank: a rank reads its share of
// the range pass and its box with ghosts, not the whole file, and never a
// pass over all of it for the stored range.
TEST(MpiRender, RanksReadOnlyTheirPartOfAMappedFile) {
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string dir = test::scratch_dir("mpi-mapped");
  const Volume v = read_volume(head);
  const std::string raw = dir + "/head_raw.nrrd";
  {
    std::ofstream out(raw, std::ios::binary);
    out << "NRRD0004\ntype: int16\ndimension: 3\nsizes: 64 64 93\nspacings: 3.2 3.2 1.5\nendian: little\n"
           "encoding: raw\n\n";
    out.write(reinterpret_cast<const char*>(v.voxels.data()), std::streamsize(v.voxels.size()));
  }
  // A quarter of the z-layers for the range pass; a quarter of the box plus ghost layers.
  render_head_reading_parts(raw, "view", int64_t(v.voxels.size()), 0.3, 0.4);
}

// An OME-Zarr (zarr-python, blosc chunks of 8^3, the bricks' size) is read
// by region on every rank: the range pass decodes each chunk once, on one
// rank; the ranks' boxes split the chunk grid on chunk boundaries into equal
// shares, and a box with its ghost voxels touches its own chunks and one
// layer more on each inner face (about a third of them on 4 ranks); and the
// image is the single process's.
TEST(MpiRender, RanksReadOnlyTheirChunksOfAnOmeZarr) {
  if (std::system("/usr/bin/python3 -c 'import zarr' 2>/dev/null") != 0)
    GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string dir = test::scratch_dir("mpi-zarr");
  const Volume v = read_volume(head);
  std::ofstream(dir + "/head.i16", std::ios::binary)
      .write(reinterpret_cast<const char*>(v.voxels.data()), std::streamsize(v.voxels.size()));
  const std::string zarr = dir + "/head.zarr";
  const std::string script =
      "import sys, numpy as np, zarr, numcodecs\n"
      "v = np.fromfile(sys.argv[1], '<i2').reshape(93, 64, 64)\n"
      "g = zarr.open_group(sys.argv[2], mode='w')\n"
      "g.create_dataset('0', data=v, chunks=(8, 8, 8), compressor=numcodecs.Blosc('zstd'))\n"
      "g.attrs['multiscales'] = [{'version': '0.4', 'axes': [{'name': a, 'type': 'space'} for a in 'zyx'], "
      "'datasets': [{'path': '0', 'coordinateTransformations': [{'type': 'scale', 'scale': [1.5, 3.2, 3.2]}]}]}]\n";
  ASSERT_EQ(run("/usr/bin/python3 -c " + quoted(script) + " " + quoted(dir + "/head.i16") + " " + quoted(zarr)).exit_code, 0);
  int64_t stored = 0;
  for (const auto& f : std::filesystem::directory_iterator(zarr + "/0"))
    if (f.path().filename().string()[0] != '.') stored += int64_t(f.file_size());
  const nlohmann::json ranks = render_head_reading_parts(zarr, "chunks", stored, 0.3, 0.45);
  const int64_t chunks = 8 * 8 * 12;
  int64_t range_total = 0, range_chunks = 0;
  for (const nlohmann::json& r : ranks) {
    // Its box with the ghost voxels: a quarter of the 8 x 8 x 12 chunks
    // (4 x 8 x 6, z then x halved), and one more chunk layer on each inner
    // face for the ghosts: 5 x 8 x 7 = 280 of 768, 36%.
    EXPECT_EQ(int64_t(r.at("bricks")), chunks / 4) << r.dump();
    EXPECT_LE(int64_t(r.at("box_chunks")), chunks * 37 / 100) << r.dump();
    EXPECT_LE(int64_t(r.at("box_chunks")), int64_t(r.at("bricks")) * 3 / 2) << r.dump();
    EXPECT_GT(int64_t(r.at("box_chunks")), 0) << r.dump();
    // What it decoded: its share of the range pass and what its box adds.
    EXPECT_LE(int64_t(r.at("chunks_read")), int64_t(r.at("range_chunks")) + int64_t(r.at("box_chunks"))) << r.dump();
    range_total += int64_t(r.at("range_bytes"));
    range_chunks += int64_t(r.at("range_chunks"));
  }
  // The range pass decodes every chunk once, on one rank.
  EXPECT_EQ(range_chunks, chunks);
  EXPECT_EQ(range_total, stored);
}

// A piece file that cannot be read makes the rank whose share holds it fail
// while reading: every rank exits 1 and rank 0 prints one line naming it.
TEST(MpiRender, ARankThatCannotReadAPieceEndsEveryRank) {
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string dir = test::scratch_dir("mpi-pvti-bad");
  const std::string pvti = write_head_pvti(head, dir);
  std::ofstream(dir + "/piece_2_3_9.vti", std::ios::trunc) << "<VTKFile type=\"ImageData\"";
  const Outcome r = run(mpirun(4) + quoted(LAMINA_MPI_EXE) + " render " + quoted(pvti) +
                        " --tf ct-skin-bone --width 32 --height 32 --out " + quoted(dir + "/x.png"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("rank "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("piece_2_3_9.vti"), std::string::npos) << r.err;
}

// With a texture budget below its box, a rank pages its box: the pages its
// bricks touch, filled from its part of the volume.
TEST(MpiRender, ARankBeyondItsBudgetPagesItsBox) {
  const std::string engine = test::data_file("ct_engine_256x256x128_u8.vti");
  const std::string flags = "--tf " + quoted(test::source_dir() + "/examples/engine.json") +
                            " --azimuth 30 --elevation 20 --gpu-memory 1";
  const Images images = render_both(engine, flags, 2, "--no-skip", "--no-termination");
  ASSERT_GT(images.single.width, 0);
  const ErrorMetrics e = compare_images(images.distributed, images.single, {.include_alpha = false});
  EXPECT_LE(e.rmse, 1e-6);
  EXPECT_LE(e.max_abs, 1e-5);
  for (const nlohmann::json& r : images.report.at("per_rank")) EXPECT_LE(r.at("texture_bytes"), 1 << 20) << r.dump();
}

// One rank cannot read its input (a truncated file given to rank 2 alone,
// through mpirun's MPMD syntax): every rank exits non-zero, rank 0 prints
// one line naming the rank and the file, and nobody waits forever.
TEST(MpiRender, AFailingRankEndsEveryRankWithOneLine) {
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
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
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("rank 2: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated.nrrd: "), std::string::npos) << r.err;
}

TEST(MpiRender, UsageErrorsAreOneLine) {
  for (const std::string flags : {"--width 0", "--tf auto", "--shading --mip"}) {
    const Outcome r = run(mpirun(2) + quoted(LAMINA_MPI_EXE) + " render phantom:blob " + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.err;
    EXPECT_EQ(r.err_lines(), 1) << flags << ": " << r.err;
  }
  // The program names itself once.
  const Outcome r = run(mpirun(2) + quoted(LAMINA_MPI_EXE) + " draw phantom:blob");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err,
            "lamina-mpi: expected the command 'render' or 'serve' (lamina-mpi render VOLUME [flags], lamina-mpi serve "
            "VOLUME... [flags])\n");
}

}  // namespace
}  // namespace lamina
