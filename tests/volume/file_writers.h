// Small writers for the reader round-trip tests: each builds a file's bytes
// the way the format's own tools lay them out, from voxel values the test knows.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace lamina::test {

// The scalar types the readers accept, f64 included (stored as f32).
enum class FileScalar { u8, i8, u16, i16, u32, i32, f32, f64 };
inline constexpr FileScalar kAllScalars[] = {FileScalar::u8,  FileScalar::i8,  FileScalar::u16, FileScalar::i16,
                                             FileScalar::u32, FileScalar::i32, FileScalar::f32, FileScalar::f64};

size_t scalar_size(FileScalar type);
const char* nrrd_name(FileScalar type);
const char* vtk_name(FileScalar type);
int nifti_code(FileScalar type);
const char* scalar_label(FileScalar type);

// `count` values that exercise the type's range (negative for signed types,
// beyond 16 bits for 32-bit ones, fractions for floats).
std::vector<double> pattern(FileScalar type, size_t count);
// The values in the file's binary form.
std::string encode(const std::vector<double>& values, FileScalar type, bool big_endian);

std::string gzip(const std::string& bytes);
std::string zlib(const std::string& bytes);
std::string base64(const std::string& bytes);

// A NIfTI-1 (348) or NIfTI-2 (540) header with vox_offset 352 / 544 and the
// 4-byte extension flag after it; fields a test does not set stay zero.
struct NiftiFields {
  int version = 1;
  bool big_endian = false;
  glm::ivec3 dims{1};
  int datatype = 2;
  int bitpix = 8;
  double pixdim[4] = {1, 1, 1, 1};  // qfac, dx, dy, dz
  double scl_slope = 0, scl_inter = 0;
  int qform_code = 0, sform_code = 0;
  double quatern[3] = {0, 0, 0};
  double qoffset[3] = {0, 0, 0};
  double srow[3][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
};
std::string nifti_file(const NiftiFields& fields, const std::string& voxel_bytes);

// A VTI array's binary payload: header + data, raw or as zlib blocks of
// `block_size` bytes, with 4- or 8-byte header words.
std::string vti_binary(const std::string& data, bool compressed, bool uint64_header, bool big_endian,
                       size_t block_size = 1 << 15);

void write_bytes(const std::string& path, const std::string& bytes);

}  // namespace lamina::test
