// Reading by path maps uncompressed files and decodes the rest once into the
// cache: the same voxels as reading the bytes in memory, never a fault on a
// short file, and a cache that is rebuilt whenever it does not match.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "volume/file_writers.h"
#include "lamina/volume/mapped_file.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/voxel_cache.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;
using test::FileScalar;

const glm::ivec3 kDims{7, 5, 3};
constexpr size_t kCount = 7 * 5 * 3;

std::string nrrd_header(FileScalar type, bool big_endian, const std::string& encoding, const std::string& extra = "") {
  return std::string("NRRD0004\ntype: ") + test::nrrd_name(type) + "\ndimension: 3\nsizes: 7 5 3\nendian: " +
         (big_endian ? "big" : "little") + "\nencoding: " + encoding + "\n" + extra;
}

std::string data_of(FileScalar type, bool big_endian = false) {
  return test::encode(test::pattern(type, kCount), type, big_endian);
}

std::string vti_appended(const std::string& payload, const std::string& type, const std::string& compressor = "") {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt32\"" +
         (compressor.empty() ? std::string() : " compressor=\"" + compressor + "\"") +
         ">\n<ImageData WholeExtent=\"0 6 0 4 0 2\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"0 6 0 4 0 2\">\n"
         "<PointData Scalars=\"s\">\n<DataArray type=\"" + type +
         "\" Name=\"s\" format=\"appended\" offset=\"0\"/>\n</PointData>\n</Piece>\n</ImageData>\n"
         "<AppendedData encoding=\"raw\">\n   _" + payload + "\n</AppendedData>\n</VTKFile>\n";
}

std::string one_line_error(const std::function<void()>& read) {
  try {
    read();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

void expect_same(const Volume& mapped, const Volume& memory, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(mapped.dims, memory.dims);
  EXPECT_EQ(mapped.type, memory.type);
  EXPECT_TRUE(mapped.voxels == memory.voxels);
  EXPECT_EQ(mapped.stored_range.min, memory.stored_range.min);
  EXPECT_EQ(mapped.stored_range.max, memory.stored_range.max);
  EXPECT_EQ(mapped.spacing, memory.spacing);
  EXPECT_EQ(mapped.origin, memory.origin);
  EXPECT_EQ(memory.voxels.mapping(), nullptr);
}

// Every uncompressed layout lamina maps: the voxels are a view of the file, equal to the in-memory read.
TEST(MappedReading, UncompressedFilesAreViewsOfTheFile) {
  const std::string dir = test::scratch_dir("mapped_views");
  ReadParams no_cache;
  no_cache.cache_dir = dir + "/cache";
  for (FileScalar type : {FileScalar::u8, FileScalar::i16, FileScalar::u32, FileScalar::f32}) {
    const std::string label = test::scalar_label(type), data = data_of(type);
    struct Case {
      std::string path, bytes;
      std::function<Volume(const std::string&)> memory;
    };
    const std::string attached = nrrd_header(type, false, "raw") + "\n" + data;
    const std::string nhdr = nrrd_header(type, false, "raw", "byte skip: 5\ndata file: " + label + ".dat\n");
    const std::string lines = nrrd_header(type, false, "raw", "line skip: 2\nbyte skip: 3\ndata file: " + label + ".lines\n");
    const std::string tail = nrrd_header(type, false, "raw", "byte skip: -1\ndata file: " + label + ".dat\n");
    test::write_bytes(dir + "/" + label + ".dat", "12345" + data);
    test::write_bytes(dir + "/" + label + ".lines", "one\ntwo\nabc" + data);
    test::NiftiFields nifti;
    nifti.dims = kDims;
    nifti.datatype = test::nifti_code(type);
    nifti.bitpix = int(8 * test::scalar_size(type));
    nifti.pixdim[1] = nifti.pixdim[2] = nifti.pixdim[3] = 1;
    test::NiftiFields nifti2 = nifti;
    nifti2.version = 2;
    RawParams raw{kDims, VoxelType(int(type))};
    const std::vector<Case> cases = {
        {label + ".raw", data, [&](const std::string& b) { return read_raw_memory(b, "raw", raw); }},
        {label + ".nrrd", attached, [&](const std::string& b) { return read_nrrd_memory(b, "nrrd"); }},
        {label + "_skip.nhdr", nhdr, [&](const std::string&) { return read_nrrd_memory(nhdr, dir + "/x.nhdr"); }},
        {label + "_lines.nhdr", lines, [&](const std::string&) { return read_nrrd_memory(lines, dir + "/x.nhdr"); }},
        {label + "_tail.nhdr", tail, [&](const std::string&) { return read_nrrd_memory(tail, dir + "/x.nhdr"); }},
        {label + ".nii", test::nifti_file(nifti, data), [&](const std::string& b) { return read_nifti_memory(b, "nii"); }},
        {label + "_2.nii", test::nifti_file(nifti2, data), [&](const std::string& b) { return read_nifti_memory(b, "nii"); }},
        {label + ".vti", vti_appended(test::vti_binary(data, false, false, false), test::vtk_name(type)),
         [&](const std::string& b) { return read_vti_memory(b, "vti"); }},
    };
    for (const Case& c : cases) {
      const std::string path = dir + "/" + c.path;
      test::write_bytes(path, c.bytes);
      const Volume mapped = c.path.ends_with(".raw") ? read_raw(path, raw, no_cache) : read_volume(path, std::nullopt, no_cache);
      ASSERT_NE(mapped.voxels.mapping(), nullptr) << path;
      expect_same(mapped, c.memory(c.bytes), path);
    }
  }
  // Nothing needed decoding, so nothing was cached.
  EXPECT_FALSE(fs::exists(dir + "/cache"));
}

// The 16 GiB cap is gone for mapped files: a header may promise anything, the
// file's length decides, checked before the map is read.
TEST(MappedReading, ShortLyingAndUnreadableFilesAreOneLineErrors) {
  const std::string dir = test::scratch_dir("mapped_errors");
  const std::string data = data_of(FileScalar::i16);
  const auto write = [&](const std::string& name, const std::string& bytes) {
    test::write_bytes(dir + "/" + name, bytes);
    return dir + "/" + name;
  };
  const std::string short_nrrd = write("short.nrrd", nrrd_header(FileScalar::i16, false, "raw") + "\n" + data.substr(0, 100));
  EXPECT_NE(one_line_error([&] { read_volume(short_nrrd); }).find("header promises 210 bytes of voxels, file holds 100"),
            std::string::npos);
  // Beyond the old 16 GiB cap, and beyond any file.
  const std::string huge = write("huge.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\n"
                                              "encoding: raw\n\n" + data);
  EXPECT_NE(one_line_error([&] { read_volume(huge); }).find("header promises 4000000000000000 bytes"), std::string::npos);
  write("short.dat", data.substr(0, 50));
  const std::string nhdr = write("short.nhdr", nrrd_header(FileScalar::i16, false, "raw", "byte skip: 20\ndata file: short.dat\n"));
  EXPECT_NE(one_line_error([&] { read_volume(nhdr); }).find("holds 30"), std::string::npos);
  test::NiftiFields nifti;
  nifti.dims = {1000, 1000, 1000};
  nifti.datatype = 16;
  nifti.bitpix = 32;
  nifti.pixdim[1] = nifti.pixdim[2] = nifti.pixdim[3] = 1;
  const std::string nii = write("lying.nii", test::nifti_file(nifti, data));
  EXPECT_NE(one_line_error([&] { read_volume(nii); }).find("header promises 4000000000 bytes"), std::string::npos);
  const std::string vti = write("short.vti", vti_appended(test::vti_binary(data, false, false, false).substr(0, 60), "Int16"));
  EXPECT_NE(one_line_error([&] { read_volume(vti); }).find("its header needs"), std::string::npos);
  EXPECT_NE(one_line_error([&] { read_raw(short_nrrd, {kDims, VoxelType::f32}); }).find("too short"), std::string::npos);
  EXPECT_NE(one_line_error([&] { read_volume(dir + "/missing.nrrd"); }).find("no such file"), std::string::npos);
  fs::create_directories(dir + "/folder.nrrd");
  EXPECT_NE(one_line_error([&] { read_volume(dir + "/folder.nrrd"); }).find("not a regular file"), std::string::npos);
  const std::string locked = write("locked.nrrd", nrrd_header(FileScalar::i16, false, "raw") + "\n" + data);
  chmod(locked.c_str(), 0);
  if (std::ifstream(locked).good()) {
    std::cout << "[ SKIPPED ] unreadable file: this user (root) reads files without permission\n";
  } else {
    EXPECT_NE(one_line_error([&] { read_volume(locked); }).find("cannot open"), std::string::npos);
  }
  // A file mapped in part: shorter than asked is refused before mapping.
  EXPECT_NE(one_line_error([&] { MappedRegion(short_nrrd, 10, 1 << 20, 1 << 20); }).find("the file holds"),
            std::string::npos);
}

ReadParams cache_params(const std::string& dir) {
  ReadParams params;
  params.cache_dir = dir;
  params.cache_min_bytes = 1;  // every decoded volume goes through the cache
  return params;
}

// Everything that needs decoding: the cached, mapped voxels equal the in-memory read's.
TEST(VoxelCache, DecodedFilesEqualTheInMemoryRead) {
  const std::string dir = test::scratch_dir("cache_formats");
  const ReadParams params = cache_params(dir + "/cache");
  std::vector<std::pair<std::string, std::string>> files;
  for (FileScalar type : {FileScalar::u8, FileScalar::i16, FileScalar::f32, FileScalar::f64}) {
    const std::string label = test::scalar_label(type);
    files.push_back({label + "_gz.nrrd", nrrd_header(type, false, "gzip", "byte skip: 3\n") + "\n" +
                                             test::gzip("abc" + data_of(type))});
    files.push_back({label + "_be.nrrd", nrrd_header(type, true, "raw") + "\n" + data_of(type, true)});
    test::NiftiFields nifti;
    nifti.dims = kDims;
    nifti.datatype = test::nifti_code(type);
    nifti.bitpix = int(8 * test::scalar_size(type));
    nifti.pixdim[1] = nifti.pixdim[2] = nifti.pixdim[3] = 1;
    files.push_back({label + ".nii.gz", test::gzip(test::nifti_file(nifti, data_of(type)))});
    files.push_back({label + "_z.vti", vti_appended(test::vti_binary(data_of(type), true, false, false, 64),
                                                    test::vtk_name(type), "vtkZLibDataCompressor")});
  }
  for (const auto& [name, bytes] : files) {
    const std::string path = dir + "/" + name;
    test::write_bytes(path, bytes);
    const Volume cached = read_volume(path, std::nullopt, params);
    ASSERT_NE(cached.voxels.mapping(), nullptr) << path;
    const Volume memory = name.ends_with(".vti")    ? read_vti_memory(bytes, path)
                          : name.ends_with(".nrrd") ? read_nrrd_memory(bytes, path)
                                                    : read_nifti_memory(bytes, path);
    expect_same(cached, memory, path);
    // The second open maps the entry it built.
    const Volume again = read_volume(path, std::nullopt, params);
    ASSERT_NE(again.voxels.mapping(), nullptr);
    EXPECT_TRUE(again.voxels == memory.voxels) << path;
  }
  // Small files keep the in-memory path by default.
  ReadParams small;
  small.cache_dir = dir + "/unused";
  EXPECT_EQ(read_volume(dir + "/i16_gz.nrrd", std::nullopt, small).voxels.mapping(), nullptr);
  EXPECT_FALSE(fs::exists(dir + "/unused"));
}

// Entries are used when they match and rebuilt when the file changed, when
// their header is damaged and when they are cut short; a failed decode leaves nothing.
TEST(VoxelCache, StaleAndCorruptEntriesAreRebuilt) {
  const std::string dir = test::scratch_dir("cache_entries");
  const ReadParams params = cache_params(dir + "/cache");
  const std::string path = dir + "/v.nrrd";
  const auto write_volume = [&](FileScalar type) {
    test::write_bytes(path, nrrd_header(type, false, "gzip") + "\n" + test::gzip(data_of(type)));
    return read_nrrd_memory(nrrd_header(type, false, "raw") + "\n" + data_of(type), path);
  };
  const Volume first = write_volume(FileScalar::u16);
  EXPECT_TRUE(read_volume(path, std::nullopt, params).voxels == first.voxels);
  std::string entry;
  for (const auto& e : fs::directory_iterator(dir + "/cache")) entry = e.path().string();
  ASSERT_FALSE(entry.empty());
  const auto patch = [&](uint64_t offset, const std::string& bytes) {
    std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(offset));
    f.write(bytes.data(), std::streamsize(bytes.size()));
  };
  // A matching entry is used as it is (its voxels are not re-checked: that would read them all).
  patch(4096, "\x7f");
  Volume used = read_volume(path, std::nullopt, params);
  EXPECT_EQ(used.voxels[0], 0x7f);
  // Damaged headers: magic, key, checksum.
  for (uint64_t offset : {0, 12, 80}) {
    patch(offset, "\x55");
    const Volume rebuilt = read_volume(path, std::nullopt, params);
    EXPECT_TRUE(rebuilt.voxels == first.voxels) << offset;
  }
  // Cut short.
  fs::resize_file(entry, fs::file_size(entry) - 10);
  EXPECT_TRUE(read_volume(path, std::nullopt, params).voxels == first.voxels);
  // The file changed (another type, so the key's size and header hash change).
  const Volume second = write_volume(FileScalar::i32);
  EXPECT_TRUE(read_volume(path, std::nullopt, params).voxels == second.voxels);
  // A truncated gzip stream: a one-line error, and no entry or temporary file left.
  fs::remove_all(dir + "/cache");
  const std::string gz = test::gzip(data_of(FileScalar::f32));
  test::write_bytes(path, nrrd_header(FileScalar::f32, false, "gzip") + "\n" + gz.substr(0, gz.size() / 2));
  EXPECT_NE(one_line_error([&] { read_volume(path, std::nullopt, params); }).find("header promises 420 bytes"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir + "/cache"));
  // A header promising far more than the stream can hold fails the same way.
  test::write_bytes(path, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1000 1000 100\nencoding: gzip\n\n" + gz);
  EXPECT_NE(one_line_error([&] { read_volume(path, std::nullopt, params); }).find("header promises 100000000 bytes"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir + "/cache"));
}

// What must be decoded in memory (no usable cache) is bounded by --memory.
TEST(VoxelCache, InMemoryDecodingIsBoundedByTheMemoryBudget) {
  const std::string dir = test::scratch_dir("cache_budget");
  const std::string path = dir + "/big.nrrd";
  test::write_bytes(path, "NRRD0004\ntype: float\ndimension: 3\nsizes: 256 256 10\nencoding: gzip\n\n" +
                              test::gzip(std::string(256 * 256 * 10 * 4, '\0')));
  ReadParams params;
  params.memory_mb = 1;
  params.cache_dir = "/proc/lamina-no-cache";  // cannot be created
  EXPECT_NE(one_line_error([&] { read_volume(path, std::nullopt, params); })
                .find("needs 3 MiB, more than the --memory budget of 1 MB"),
            std::string::npos);
  // With a cache, the same budget works: the voxels are mapped.
  params.cache_dir = dir + "/cache";
  EXPECT_NE(read_volume(path, std::nullopt, params).voxels.mapping(), nullptr);
}

}  // namespace
}  // namespace lamina
