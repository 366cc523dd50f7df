// libFuzzer target: DICOM series assembly (volume/dicom_series.h), the code
// lamina runs around GDCM: grouping, choosing a series, ordering, spacing,
// consistency checks and pixel conversion, on image headers and pixel bytes
// taken from the input. GDCM's own parsing is not fuzzed here: Debian builds
// it with asserts that abort on some malformed files (see docs/dicom.md).
//
// Input (text): line 1 is the --series choice ("-": none); then one line per image
//   FILE UID COLS ROWS FRAMES FRAME SPP BITS STORED HIGH SIGNED PSR PSC PX PY PZ R0 R1 R2 C0 C1 C2 SLOPE INTER DEPTH BYTES
// where "-" for PSR, PX or R0 leaves pixel spacing, position or orientation
// absent; after a line "--", the bytes every file's BYTES pixel bytes repeat.
#include <cmath>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/volume/dicom_series.h"

namespace {

bool number(const std::string& token, double& out) {
  char* end = nullptr;
  out = std::strtod(token.c_str(), &end);
  return end && *end == '\0' && end != token.c_str();
}

bool count(const std::string& token, int limit, int& out) {
  double v = 0;
  if (!number(token, v) || !(v >= -limit && v <= limit)) return false;
  out = int(v);
  return true;
}

// One image line; false when it does not hold the 26 fields.
bool parse_image(const std::string& line, lamina::DicomImage& image, int& bytes) {
  std::istringstream in(line);
  std::vector<std::string> t;
  for (std::string token; in >> token;) t.push_back(token);
  if (t.size() != 26) return false;
  image.file = t[0];
  image.series_uid = t[1];
  double d[26] = {};
  int n[11] = {};
  for (int i = 2; i <= 10; ++i)
    if (!count(t[size_t(i)], 1 << 16, n[i])) return false;
  image.columns = n[2];
  image.rows = n[3];
  image.frames_in_file = n[4];
  image.frame = n[5];
  image.samples_per_pixel = n[6];
  image.bits_allocated = n[7];
  image.bits_stored = n[8];
  image.high_bit = n[9];
  image.is_signed = n[10] != 0;
  for (int i = 11; i <= 24; ++i)
    if (t[size_t(i)] != "-" && !number(t[size_t(i)], d[i])) return false;
  if (t[11] != "-") image.pixel_spacing = glm::dvec2(d[11], d[12]);
  if (t[13] != "-") image.position = glm::dvec3(d[13], d[14], d[15]);
  if (t[16] != "-") image.orientation = std::array<double, 6>{d[16], d[17], d[18], d[19], d[20], d[21]};
  image.slope = d[22];
  image.intercept = d[23];
  image.slice_spacing = d[24];
  return count(t[25], 1 << 20, bytes) && bytes >= 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t cut = text.find("\n--\n");
  const std::string head = text.substr(0, cut);
  const std::string tail = cut == std::string::npos ? std::string() : text.substr(cut + 4);

  std::istringstream lines(head);
  std::string choice;
  std::getline(lines, choice);
  if (choice == "-") choice.clear();
  std::vector<lamina::DicomImage> images;
  std::map<std::string, int> bytes_of;
  for (std::string line; std::getline(lines, line) && images.size() < 64;) {
    lamina::DicomImage image;
    int bytes = 0;
    if (!parse_image(line, image, bytes)) continue;
    bytes_of.emplace(image.file, bytes);
    images.push_back(image);
  }
  if (images.empty()) return 0;

  std::map<std::string, std::string> pixels;
  const auto pixels_of = [&](const lamina::DicomImage& image) -> std::string_view {
    auto it = pixels.find(image.file);
    if (it == pixels.end()) {
      std::string bytes(size_t(bytes_of[image.file]), '\0');
      for (size_t i = 0; !tail.empty() && i < bytes.size(); ++i) bytes[i] = tail[i % tail.size()];
      it = pixels.emplace(image.file, std::move(bytes)).first;
    }
    return it->second;
  };
  lamina::DicomAssembleParams params;
  params.max_bytes = uint64_t(16) << 20;
  try {
    const std::vector<lamina::DicomSeries> series = lamina::group_dicom_series(images);
    const lamina::DicomSeries& chosen = lamina::choose_dicom_series(series, choice, "fuzz");
    const lamina::Volume v = lamina::assemble_dicom_series(chosen, "fuzz", pixels_of, params);
    // A volume that assembles must be self-consistent: sizes, spacing, an orthonormal frame.
    if (v.voxels.size() != size_t(v.voxel_count()) * lamina::voxel_size(v.type)) __builtin_trap();
    for (int a = 0; a < 3; ++a)
      if (!(v.spacing[a] > 0) || !std::isfinite(v.spacing[a]) || std::abs(glm::length(v.direction[a]) - 1) > 1e-6)
        __builtin_trap();
    if (std::abs(std::abs(glm::determinant(v.direction)) - 1) > 1e-6) __builtin_trap();
    if (v.dims.z != int(chosen.images.size())) __builtin_trap();
  } catch (const lamina::Error& e) {
    const std::string_view m = e.what();
    if (m.find('\n') != std::string_view::npos) __builtin_trap();
    if (e.kind != lamina::ErrorKind::bad_input && e.kind != lamina::ErrorKind::usage) __builtin_trap();
  }
  return 0;
}
