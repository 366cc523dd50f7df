// The lamina executable as a user meets it: exit codes (0 ok, 1 bad input,
// 2 usage, 3 GL), one-line errors naming the file, the default render, the
// JSON report, info, compare, both backends, a volume beyond the GL texture
// limit and a tiny bench run. Every test runs the real binary (LAMINA_EXE).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "image/image.h"
#include "support/test_support.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
  int err_lines() const { return int(std::count(err.begin(), err.end(), '\n')); }
};

// Runs `lamina ARGS` in `cwd` (default: a scratch folder), capturing stdout and stderr in files.
Outcome lamina(const std::string& args, const std::string& cwd = "") {
  static int counter = 0;
  const std::string dir = test::scratch_dir("cli-run-" + std::to_string(counter++));
  const std::string where = cwd.empty() ? dir : cwd;
  const std::string command = "cd " + quoted(where) + " && " + quoted(LAMINA_EXE) + " " + args + " > " +
                              quoted(dir + "/out.txt") + " 2> " + quoted(dir + "/err.txt");
  const int status = std::system(command.c_str());
  Outcome r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir + "/out.txt");
  r.err = read_text(dir + "/err.txt");
  return r;
}

std::string bad_dir() { return test::source_dir() + "/tests/data/bad"; }

// Raw files carry their parameters in the name: NAME__4x4x4_u16.raw.
std::string raw_flags(const std::string& name) {
  const size_t mark = name.rfind("__");
  if (mark == std::string::npos || !name.ends_with(".raw")) return "";
  int x = 0, y = 0, z = 0;
  char type[16] = {};
  if (std::sscanf(name.c_str() + mark + 2, "%dx%dx%d_%15[a-z0-9]", &x, &y, &z, type) != 4) return "";
  return " --raw-dims " + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(z) + " --raw-type " +
         type;
}

std::map<std::string, std::string> read_manifest() {
  std::map<std::string, std::string> expected;
  std::ifstream in(bad_dir() + "/manifest.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) expected[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return expected;
}

TEST(Cli, EveryBadFileExitsOneWithOneLineNamingIt) {
  const std::map<std::string, std::string> manifest = read_manifest();
  int volumes = 0, transfer_functions = 0;
  for (const auto& entry : fs::directory_iterator(bad_dir())) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(".py") || name.ends_with(".tsv")) continue;
    const std::string path = entry.path().string();
    SCOPED_TRACE(name);
    // Volumes go through info (the readers, no GL); transfer functions through render.
    const bool tf = name.starts_with("tf_");
    const Outcome r = tf ? lamina("render phantom:box --width 8 --height 8 --tf " + quoted(path))
                     : lamina("info " + quoted(path) + raw_flags(name));
    (tf ? transfer_functions : volumes)++;
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    if (auto it = manifest.find(name); it != manifest.end()) {
      EXPECT_NE(r.err.find(it->second), std::string::npos) << r.err << "expected: " << it->second;
    }
  }
  EXPECT_GE(volumes, 80);
  EXPECT_GE(transfer_functions, 20);
}

TEST(Cli, UsageErrorsExitTwo) {
  const char* cases[] = {
      "render --no-such-flag",
      "render --width abc",
      "render --width 0",
      "render --slices 10 --sample-distance 0.5",
      "render --mode nonsense",
      "render --backend nonsense",
      "render --frames 0",
      "info",
      "compare only-one.png",
      "bench --densities 0",
      "bench --view 30",
      "bench --modes reference",
  };
  for (const char* args : cases) {
    SCOPED_TRACE(args);
    const Outcome r = lamina(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_EQ(r.err.rfind("lamina: ", 0), 0u) << r.err;
  }
  const Outcome unknown = lamina("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("frobnicate: unknown command"), std::string::npos) << unknown.err;
}

TEST(Cli, RenderWithNoArgumentsWritesThePhantom) {
  const std::string cwd = test::scratch_dir("cli-default-render");
  const Outcome r = lamina("render", cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "lamina-phantom.png\n");
  EXPECT_TRUE(r.err.empty()) << r.err;
  const Image png = read_png(cwd + "/lamina-phantom.png");
  EXPECT_EQ(png.width, 512);
  EXPECT_EQ(png.height, 512);
  // The Marschner-Lobb phantom fills a good part of the picture over black.
  int lit = 0;
  for (const glm::vec4& p : png.pixels) lit += p.x + p.y + p.z > 0.05f;
  EXPECT_GT(lit, 512 * 512 / 10);
}

TEST(Cli, JsonReportHasTheSettingsAndFrameTimes) {
  const std::string cwd = test::scratch_dir("cli-json");
  const Outcome r = lamina("render phantom:blob --json --frames 3 --width 64 --height 48 --out blob.png", cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("mode"), "slice3d");
  EXPECT_TRUE(j.at("backend") == "egl" || j.at("backend") == "osmesa") << j.at("backend");
  EXPECT_FALSE(j.at("gl_renderer").get<std::string>().empty());
  EXPECT_EQ(j.at("width"), 64);
  EXPECT_EQ(j.at("height"), 48);
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_GT(j.at("slices").get<int>(), 0);
  EXPECT_DOUBLE_EQ(j.at("sample_distance").get<double>(), 0.5);   // 2 per voxel of spacing 1
  const double median = j.at("frame_ms").at("median"), min = j.at("frame_ms").at("min"),
               max = j.at("frame_ms").at("max");
  EXPECT_LE(min, median);
  EXPECT_LE(median, max);
  EXPECT_GT(min, 0);
  EXPECT_TRUE(fs::exists(cwd + "/blob.png"));
}

TEST(Cli, EachBackendRendersTheSamePicture) {
  const std::string cwd = test::scratch_dir("cli-backends");
  for (const std::string backend : {"osmesa", "egl"}) {
    SCOPED_TRACE(backend);
    const Outcome r = lamina("render phantom:shell --json --width 48 --height 48 --backend " + backend + " --out " +
                             backend + ".png --out-float " + backend + ".pfm",
                         cwd);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out).at("backend"), backend);
  }
  const Outcome c = lamina("compare osmesa.pfm egl.pfm", cwd);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_LE(nlohmann::json::parse(c.out).at("rmse").get<double>(), 1e-4) << c.out;
}

TEST(Cli, CompareOfAnImageWithItselfIsExact) {
  const std::string cwd = test::scratch_dir("cli-compare");
  ASSERT_EQ(lamina("render phantom:blob --width 32 --height 32 --out a.png --out-float a.pfm", cwd).exit_code, 0);
  ASSERT_EQ(lamina("render phantom:shell --width 32 --height 32 --out b.png", cwd).exit_code, 0);
  for (const char* file : {"a.png", "a.pfm"}) {
    const Outcome same = lamina(std::string("compare ") + file + " " + file, cwd);
    ASSERT_EQ(same.exit_code, 0) << same.err;
    const nlohmann::json j = nlohmann::json::parse(same.out);
    EXPECT_EQ(j.at("rmse").get<double>(), 0.0) << same.out;
    EXPECT_EQ(j.at("max_abs").get<double>(), 0.0) << same.out;
    EXPECT_EQ(j.at("psnr"), "inf") << same.out;
  }
  const Outcome other = lamina("compare a.png b.png", cwd);
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_GT(nlohmann::json::parse(other.out).at("rmse").get<double>(), 1e-3) << other.out;
  const Outcome missing = lamina("compare a.png nowhere.png", cwd);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nowhere.png"), std::string::npos) << missing.err;
}

TEST(Cli, InfoOnASharedFile) {
  LAMINA_REQUIRE_SHARED(head, "ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Outcome json = lamina("info --json " + quoted(head));
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j.at("dims"), nlohmann::json({64, 64, 93}));
  EXPECT_EQ(j.at("type"), "i16");
  EXPECT_EQ(j.at("spacing"), nlohmann::json({3.2, 3.2, 1.5}));
  EXPECT_EQ(j.at("stored_range"), nlohmann::json({0.0, 3926.0}));
  const Outcome text = lamina("info " + quoted(head));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("64 x 64 x 93"), std::string::npos) << text.out;
}

void write_wide_raw(const std::string& path, int width, int rows) {
  std::ofstream raw(path, std::ios::binary);
  for (int i = 0; i < width * rows; ++i) raw.put(char(i % 251));
}

// 4096 samples wide: beyond llvmpipe's 3D texture limit (2048): slice3d
// pages it, with no warning and no change of mode. Zoomed so the
// 4-voxel-thin slab covers pixels: an empty picture would add its own warning.
TEST(Cli, VolumeBeyondThe3dTextureLimitRendersInSlice3d) {
  const std::string cwd = test::scratch_dir("cli-wide");
  write_wide_raw(cwd + "/wide.raw", 4096, 4 * 4);
  const Outcome r =
      lamina("render wide.raw --raw-dims 4096,4,4 --raw-type u8 --width 16 --height 16 --zoom 300 --json", cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err_lines(), 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("mode"), "slice3d");
  EXPECT_GT(j.at("work").at("pages_resident").get<int64_t>(), 0) << r.out;
  EXPECT_TRUE(fs::exists(cwd + "/lamina-wide.png"));
}

// 65536 samples wide: beyond every GL implementation's 2D texture limit
// (GPUs stop at 16384 or 32768). slice3d pages it; slice2d cannot hold its
// slices and splat not its float copy (2 MiB) within 1 MB: exit code 1 and one line
// naming the file, the mode and the size.
TEST(Cli, InCoreModesSayWhatTheyCannotHold) {
  const std::string cwd = test::scratch_dir("cli-too-wide");
  write_wide_raw(cwd + "/wide.raw", 65536, 4 * 2);
  const std::string render = "render wide.raw --raw-dims 65536,4,2 --raw-type u8 --width 16 --height 16 --zoom 1000";
  const Outcome paged = lamina(render, cwd);
  EXPECT_EQ(paged.exit_code, 0) << paged.err;
  for (const std::string mode : {"slice2d", "splat"}) {
    const Outcome r = lamina(render + " --mode " + mode + " --gpu-memory 1 --out " + mode + ".png", cwd);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find("wide.raw"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(mode + " cannot hold 65536x4x2 u8"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(cwd + "/" + mode + ".png"));
  }
}

TEST(Cli, BenchHelp) {
  const Outcome r = lamina("bench --help");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* flag : {"--quick", "--out", "--datasets", "--densities", "--frames", "--precision", "--no-peers"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
}

// Splits one CSV line, honouring double quotes.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted_field = false;
  for (char c : line) {
    if (c == '"')
      quoted_field = !quoted_field;
    else if (c == ',' && !quoted_field)
      fields.emplace_back();
    else
      fields.back() += c;
  }
  return fields;
}

TEST(Cli, TinyBenchWritesTheCsv) {
  const std::string out = test::scratch_dir("cli-bench");
  const Outcome r = lamina("bench --datasets phantom --densities 1,2 --frames 1 --rounds 2 --width 32 --height 32 "
                       "--view 30,20 --no-peers --no-precision --out " + quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(out + "/bench.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const std::vector<std::string> header = csv_fields(line);
  for (const char* column : {"mode", "dataset", "view", "samples_per_voxel", "sample_distance", "frame_ms_median",
                             "frame_ms_min", "frame_ms_max", "rmse", "psnr", "max_abs", "p99", "gl_renderer"})
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << column;
  auto column = [&](const char* name) { return size_t(std::find(header.begin(), header.end(), name) - header.begin()); };
  std::map<std::string, int> rows_per_mode;
  while (std::getline(csv, line)) {
    const std::vector<std::string> f = csv_fields(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    EXPECT_EQ(f[column("dataset")], "phantom");
    EXPECT_EQ(f[column("view")], "az30_el20");
    const double rmse = std::stod(f[column("rmse")]);
    EXPECT_GT(rmse, 0);
    EXPECT_LT(rmse, 0.1) << line;
    EXPECT_GT(std::stod(f[column("frame_ms_median")]), 0);
    EXPECT_EQ(f[column("frames")], "2") << "one frame in each of two rounds, merged: " << line;
    ++rows_per_mode[f[column("mode")]];
  }
  EXPECT_EQ(rows_per_mode["slice3d"], 2);
  // Every mode of the default list is either measured at both densities or
  // skipped with one line on stderr naming it.
  for (const std::string mode : {"slice3d+preintegrated", "slice2d", "splat"}) {
    if (rows_per_mode.count(mode))
      EXPECT_EQ(rows_per_mode[mode], 2) << mode;
    else
      EXPECT_NE(r.err.find("skipping " + mode + " on phantom: "), std::string::npos) << r.err;
  }
  EXPECT_TRUE(fs::exists(out + "/summary.md"));
  EXPECT_TRUE(fs::exists(out + "/reference/phantom-default-az30_el20-32x32.pfm"));
}

}  // namespace
}  // namespace lamina
