// The lamina executable as a user meets it: exit codes (0 ok, 1 bad input,
// 2 usage, 3 GL), one-line errors naming the file, the default render, the
// JSON report, info, compare, both backends, a volume beyond the GL texture
// limit and a tiny bench run. Every test runs the real binary (LAMINA_EXE).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "lamina/image/image.h"
#include "support/test_support.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

const auto quoted = test::shell_quote;
using Outcome = test::CommandOutcome;

// Runs `lamina ARGS` in `cwd` (default: a scratch folder).
Outcome lamina(const std::string& args, const std::string& cwd = "") {
  return test::run_command(quoted(LAMINA_EXE) + " " + args, cwd);
}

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

TEST(Cli, EveryBadFileExitsOneWithOneLineNamingIt) {
  const std::map<std::string, std::string> manifest = test::read_bad_inputs_manifest();
  int volumes = 0, transfer_functions = 0;
  for (const auto& entry : fs::directory_iterator(test::bad_inputs_dir())) {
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

// --ray-end: the reference's rays end at a depth per pixel read from a
// one-channel PFM; +inf everywhere is the picture without it, a depth at
// the eye leaves nothing, another size is one line naming the file.
TEST(Cli, RayEndsForTheReference) {
  const std::string cwd = test::scratch_dir("cli-ray-end");
  const auto write_depths = [&](const std::string& name, int size, float depth) {
    std::ofstream out(cwd + "/" + name, std::ios::binary);
    out << "Pf\n" << size << " " << size << "\n-1.0\n";
    const std::vector<float> depths(size_t(size) * size_t(size), depth);
    out.write(reinterpret_cast<const char*>(depths.data()), std::streamsize(depths.size() * sizeof(float)));
  };
  write_depths("none.pfm", 16, std::numeric_limits<float>::infinity());
  write_depths("eye.pfm", 16, 0.0f);
  write_depths("small.pfm", 8, 1.0f);
  const std::string scene = "render phantom:box --mode reference --width 16 --height 16 --azimuth 30 ";
  ASSERT_EQ(lamina(scene + "--out-float plain.pfm", cwd).exit_code, 0);
  const Outcome none = lamina(scene + "--ray-end none.pfm --out-float none_out.pfm", cwd);
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_EQ(compare_images(read_pfm(cwd + "/none_out.pfm"), read_pfm(cwd + "/plain.pfm")).max_abs, 0.0);
  const Outcome eye = lamina(scene + "--ray-end eye.pfm --out-float eye_out.pfm", cwd);
  ASSERT_EQ(eye.exit_code, 0) << eye.err;
  float brightest = 0;  // over the black background
  for (const glm::vec4& p : read_pfm(cwd + "/eye_out.pfm").pixels) brightest = std::max({brightest, p.x, p.y, p.z});
  EXPECT_EQ(brightest, 0.0f);
  const Outcome small = lamina(scene + "--ray-end small.pfm", cwd);
  EXPECT_EQ(small.exit_code, 1) << small.err;
  EXPECT_EQ(small.err_lines(), 1) << small.err;
  EXPECT_NE(small.err.find("small.pfm"), std::string::npos) << small.err;
  EXPECT_EQ(lamina("render phantom:box --width 16 --height 16 --ray-end none.pfm", cwd).exit_code, 2);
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
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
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

// --memory: a budget the mode cannot work in, or below --gpu-memory where
// textures are host memory (llvmpipe), is one line and exit code 1; a
// workable one renders the same picture as no budget.
TEST(Cli, MemoryBudget) {
  const std::string cwd = test::scratch_dir("cli-memory");
  write_wide_raw(cwd + "/v.raw", 64, 48 * 40);
  const std::string render = "render v.raw --raw-dims 64,48,40 --raw-type u8 --width 32 --height 32 --tf ct-bone";
  const Outcome small = lamina(render + " --memory 64 --out small.png", cwd);
  EXPECT_EQ(small.exit_code, 1) << small.err;
  EXPECT_EQ(small.err_lines(), 1) << small.err;
  EXPECT_NE(small.err.find("--memory: 64 MB is too small: this needs at least"), std::string::npos) << small.err;
  const Outcome over = lamina(render + " --memory 1000 --gpu-memory 2000 --out over.png --json", cwd);
  if (over.exit_code == 0) {
    EXPECT_EQ(nlohmann::json::parse(over.out).at("gl_renderer").get<std::string>().find("llvmpipe"), std::string::npos);
  } else {
    EXPECT_EQ(over.exit_code, 1) << over.err;
    EXPECT_EQ(over.err_lines(), 1) << over.err;
    EXPECT_NE(over.err.find("--memory: 1000 MB is less than --gpu-memory 2000 MB"), std::string::npos) << over.err;
  }
  const Outcome budget = lamina(render + " --memory 400 --out budget.png", cwd);
  ASSERT_EQ(budget.exit_code, 0) << budget.err;
  const Outcome free = lamina(render + " --out free.png", cwd);
  ASSERT_EQ(free.exit_code, 0) << free.err;
  const auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(cwd + "/budget.png"), bytes(cwd + "/free.png"));
  EXPECT_FALSE(fs::exists(cwd + "/small.png"));
}

// The optional GL paths forced off from the command line, as a desktop GPU
// takes them: --json says which were taken, an 8-bit volume stays R8 (one
// byte a voxel), a simulated memory answer pages it, the volume's filtering
// is the probe's choice or the forced one, and a bad value is a usage error.
TEST(Cli, GlPathsCanBeForcedOff) {
  const std::string cwd = test::scratch_dir("cli-gl-paths");
  write_wide_raw(cwd + "/v.raw", 256, 192 * 160);
  const std::string render = "render v.raw --raw-dims 256,192,160 --raw-type u8 --width 32 --height 32 --tf ct-bone --json";
  const std::string gpu = " --no-framebuffer-fetch --no-software-texels --gpu-memory-query ";
  const Outcome whole = lamina(render + gpu + "512 --out whole.png", cwd);
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const nlohmann::json w = nlohmann::json::parse(whole.out);
  EXPECT_FALSE(w.at("gl_paths").at("framebuffer_fetch").get<bool>());
  EXPECT_FALSE(w.at("gl_paths").at("software_texels").get<bool>());
  EXPECT_EQ(w.at("gl_paths").at("gpu_memory_query").get<std::string>(), "512");
  EXPECT_EQ(w.at("work").at("texture_bytes").get<int64_t>(), 256 * 192 * 160);
  EXPECT_EQ(w.at("work").at("pages_resident").get<int64_t>(), 0);
  // 4 MB free, a budget of 3 MB: the 7.5 MB volume is paged, into R8 pages.
  const Outcome paged = lamina(render + gpu + "4 --out paged.png", cwd);
  ASSERT_EQ(paged.exit_code, 0) << paged.err;
  const nlohmann::json p = nlohmann::json::parse(paged.out);
  EXPECT_GT(p.at("work").at("pages_resident").get<int64_t>(), 0);
  EXPECT_LE(p.at("work").at("texture_bytes").get<int64_t>(), 3 << 20);
  const Outcome bad = lamina(render + " --gpu-memory-query lots --out bad.png", cwd);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_EQ(bad.err_lines(), 1) << bad.err;
  EXPECT_NE(bad.err.find("--gpu-memory-query"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(cwd + "/bad.png"));
  // The volume's filtering: the driver's where its probe passes (softpipe's
  // fails), or as forced.
  const bool softpipe = w.at("gl_renderer").get<std::string>().find("softpipe") != std::string::npos;
  EXPECT_EQ(w.at("gl_paths").at("volume_filtering").get<std::string>(), softpipe ? "shader" : "driver");
  for (const std::string forced : {"shader", "driver"}) {
    const Outcome f = lamina(render + " --volume-filtering " + forced + " --out forced.png", cwd);
    ASSERT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(nlohmann::json::parse(f.out).at("gl_paths").at("volume_filtering").get<std::string>(), forced);
  }
  const Outcome bad_filter = lamina(render + " --volume-filtering linear --out bad.png", cwd);
  EXPECT_EQ(bad_filter.exit_code, 2) << bad_filter.err;
  EXPECT_NE(bad_filter.err.find("--volume-filtering"), std::string::npos) << bad_filter.err;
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

namespace lamina {
namespace {

// A VTK image (2 x 2 x 3 points) with point scalars, a point vector and cell
// data, as a .vti, a .pvti of two pieces and a legacy .vtk: `lamina info`
// lists the arrays, says which one it read, and gives its geometry.
TEST(Cli, InfoListsTheArraysOfVtkFiles) {
  const std::string cwd = test::scratch_dir("cli-vtk-arrays");
  const auto vti = [](const std::string& extent, const std::string& density, const std::string& velocity,
                      const std::string& cells) {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
           "<ImageData WholeExtent=\"" + extent + "\" Origin=\"1 2 3\" Spacing=\"0.5 1 2\">\n<Piece Extent=\"" +
           extent + "\">\n<PointData Scalars=\"density\">\n"
           "<DataArray type=\"Float32\" Name=\"density\" format=\"ascii\">" + density + "</DataArray>\n"
           "<DataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">" + velocity +
           "</DataArray>\n</PointData>\n<CellData>\n<DataArray type=\"Int16\" Name=\"label\" format=\"ascii\">" + cells +
           "</DataArray>\n</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
  };
  // `tuples` vectors, the first (3, 4, 0), the others zero.
  const auto velocity = [](int tuples) {
    std::string v = "3 4 0";
    for (int n = 1; n < tuples; ++n) v += " 0 0 0";
    return v;
  };
  std::ofstream(cwd + "/a.vti") << vti("0 1 0 1 0 2", "0 1 2 3 4 5 6 7 8 9 10 11", velocity(12), "7 9");
  std::ofstream(cwd + "/p_0.vti") << vti("0 1 0 1 0 1", "0 1 2 3 4 5 6 7", velocity(8), "7");
  std::ofstream(cwd + "/p_1.vti") << vti("0 1 0 1 1 2", "4 5 6 7 8 9 10 11", velocity(8).replace(0, 5, "0 0 0"), "9");
  std::ofstream(cwd + "/p.pvti")
      << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "<PImageData WholeExtent=\"0 1 0 1 0 2\" GhostLevel=\"0\" Origin=\"1 2 3\" Spacing=\"0.5 1 2\">\n"
         "<PPointData Scalars=\"density\"><PDataArray type=\"Float32\" Name=\"density\"/>"
         "<PDataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\"/></PPointData>\n"
         "<PCellData><PDataArray type=\"Int16\" Name=\"label\"/></PCellData>\n"
         "<Piece Extent=\"0 1 0 1 0 1\" Source=\"p_0.vti\"/>\n<Piece Extent=\"0 1 0 1 1 2\" Source=\"p_1.vti\"/>\n"
         "</PImageData>\n</VTKFile>\n";
  std::ofstream(cwd + "/l.vtk") << "# vtk DataFile Version 3.0\nlamina\nASCII\nDATASET STRUCTURED_POINTS\n"
                                   "DIMENSIONS 2 2 3\nSPACING 0.5 1 2\nORIGIN 1 2 3\nCELL_DATA 2\nSCALARS label short\n"
                                   "LOOKUP_TABLE default\n7 9\nPOINT_DATA 12\nSCALARS density float\n"
                                   "0 1 2 3 4 5 6 7 8 9 10 11\nVECTORS velocity float\n"
                                << velocity(12) << "\n";
  for (const std::string file : {"a.vti", "p.pvti", "l.vtk"}) {
    SCOPED_TRACE(file);
    const Outcome text = lamina("info " + file, cwd);
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.out.find("array       'density' (point data, "), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("array       'velocity' (point data, "), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("3 components)"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("array       'label' (cell data, "), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("read        density\n"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("dims        2 x 2 x 3"), std::string::npos) << text.out;

    const Outcome velocity = lamina("info --json --array velocity " + file, cwd);
    ASSERT_EQ(velocity.exit_code, 0) << velocity.err;
    const nlohmann::json v = nlohmann::json::parse(velocity.out);
    EXPECT_EQ(v.at("array"), "velocity (magnitude)");
    EXPECT_EQ(v.at("arrays").size(), 3u);
    EXPECT_EQ(v.at("stored_range"), nlohmann::json({0.0, 5.0}));  // |(3, 4, 0)| = 5
    EXPECT_EQ(v.at("origin"), nlohmann::json({0.75, 1.5, 2.0}));  // points' box, half a voxel out

    // Cell data: one sample per cell, the box exactly the points' extent.
    const Outcome cells = lamina("info --json --array label " + file, cwd);
    ASSERT_EQ(cells.exit_code, 0) << cells.err;
    const nlohmann::json c = nlohmann::json::parse(cells.out);
    EXPECT_EQ(c.at("dims"), nlohmann::json({1, 1, 2}));
    EXPECT_EQ(c.at("origin"), nlohmann::json({1.0, 2.0, 3.0}));
    EXPECT_EQ(c.at("stored_range"), nlohmann::json({7.0, 9.0}));

    const Outcome component = lamina("info --json --array velocity --component 1 " + file, cwd);
    ASSERT_EQ(component.exit_code, 0) << component.err;
    EXPECT_EQ(nlohmann::json::parse(component.out).at("stored_range"), nlohmann::json({0.0, 4.0}));
    const Outcome missing = lamina("info --array pressure " + file, cwd);
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("no array named 'pressure'"), std::string::npos) << missing.err;
  }
  EXPECT_EQ(lamina("info --component -1 a.vti", cwd).exit_code, 2);
  EXPECT_EQ(lamina("info --array density phantom:box", cwd).exit_code, 2);
}

// A ParaView-style preset collection: a Step colour map and a categorical preset.
std::string write_collection(const std::string& dir) {
  const std::string path = dir + "/collection.json";
  std::ofstream(path) << R"([
    {"Name": "Steps", "ColorSpace": "Step", "RGBPoints": [0, 1, 0, 0, 0.5, 0, 1, 0, 1, 0, 0, 1]},
    {"Name": "Labels", "IndexedColors": [1, 0, 0, 0, 1, 0], "Annotations": ["0", "air", "1", "tissue", "2", "bone"]}
  ])";
  return path;
}

TEST(Cli, PresetCollectionsByName) {
  const std::string dir = test::scratch_dir("cli-presets");
  const std::string file = write_collection(dir);
  const Outcome list = lamina("presets " + quoted(file));
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(list.out, "Steps\nLabels\n");
  const Outcome step = lamina("render phantom:blob --width 32 --height 32 --tf " + quoted(file + ":Steps"), dir);
  EXPECT_EQ(step.exit_code, 0) << step.err;
  // Two presets and no name, or a name that is not there: one line naming the file.
  for (const std::string& spec : {file, file + ":Nope"}) {
    const Outcome bad = lamina("render phantom:blob --width 32 --height 32 --tf " + quoted(spec), dir);
    EXPECT_EQ(bad.exit_code, 1) << bad.err;
    EXPECT_EQ(bad.err_lines(), 1) << bad.err;
    EXPECT_NE(bad.err.find(file + ": "), std::string::npos) << bad.err;
  }
  const Outcome opacity = lamina("render phantom:blob --tf " + quoted(file + ":Steps") + " --opacity 0:x", dir);
  EXPECT_EQ(opacity.exit_code, 2) << opacity.err;
  EXPECT_EQ(opacity.err_lines(), 1) << opacity.err;
}

TEST(Cli, CategoricalPresetsNeedIntegerLabelsAndALabelMode) {
  const std::string dir = test::scratch_dir("cli-labels");
  const std::string file = write_collection(dir);
  // The blob phantom is float data, not labels.
  const Outcome floats = lamina("render phantom:blob --width 32 --height 32 --tf " + quoted(file + ":Labels"), dir);
  EXPECT_EQ(floats.exit_code, 1) << floats.err;
  EXPECT_NE(floats.err.find("integer label"), std::string::npos) << floats.err;
  // An 8^3 u8 label volume: slice3d classifies it, slice2d refuses in one line.
  std::string labels(512, '\0');
  for (size_t i = 0; i < labels.size(); i++) labels[i] = char(i % 8 < 4 ? 1 : 2);
  std::ofstream(dir + "/labels.raw", std::ios::binary) << labels;
  const std::string volume = quoted(dir + "/labels.raw") + " --raw-dims 8,8,8 --raw-type u8 --width 32 --height 32 --tf " +
                             quoted(file + ":Labels");
  const Outcome ok = lamina("render " + volume + " --opacity 1:0.3,2:1", dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const Outcome slice2d = lamina("render " + volume + " --mode slice2d", dir);
  EXPECT_EQ(slice2d.exit_code, 2) << slice2d.err;
  EXPECT_EQ(slice2d.err_lines(), 1) << slice2d.err;
}

}  // namespace
}  // namespace lamina
