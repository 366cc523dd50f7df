// DICOM files through GDCM: GDCM parses the files and decodes every transfer
// syntax it supports; lamina only picks the attributes a volume needs.
#include "lamina/volume/dicom.h"

#include <gdcmDataSet.h>
#include <gdcmFile.h>
#include <gdcmImage.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmStringFilter.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"

namespace fs = std::filesystem;

namespace lamina {

using namespace detail;

namespace {

const gdcm::Tag kPixelData(0x7fe0, 0x0010);

// Runs GDCM work with its trace output off and its exceptions as one-line errors naming `source`.
template <typename Work>
auto guarded(const std::string& source, Work work) {
  static const bool quiet = [] {
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
    return true;
  }();
  (void)quiet;
  try {
    return work();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw_bad_input(source, "damaged DICOM file (GDCM: " + quote(trim(e.what()), 120) + ")");
  }
}

// The codec libraries under GDCM (IJG JPEG, OpenJPEG) print their diagnostics
// straight to stderr; lamina reports a failed decode as one line of its own, so
// stderr is closed while they run (the volume readers run on one thread).
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = dup(2);
    const int null = open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) dup2(null, 2);
    if (null >= 0) close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      dup2(saved_, 2);
      close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

// The transfer syntaxes Debian's GDCM decodes (IJG JPEG 8/12/16-bit, CharLS, OpenJPEG, RLE).
bool decodable(gdcm::TransferSyntax::TSType ts) {
  using TS = gdcm::TransferSyntax;
  switch (ts) {
    case TS::ImplicitVRLittleEndian:
    case TS::ExplicitVRLittleEndian:
    case TS::DeflatedExplicitVRLittleEndian:
    case TS::ExplicitVRBigEndian:
    case TS::ImplicitVRBigEndianPrivateGE:
    case TS::JPEGBaselineProcess1:
    case TS::JPEGExtendedProcess2_4:
    case TS::JPEGLosslessProcess14:
    case TS::JPEGLosslessProcess14_1:
    case TS::JPEGLSLossless:
    case TS::JPEGLSNearLossless:
    case TS::JPEG2000Lossless:
    case TS::JPEG2000:
    case TS::RLELossless: return true;
    default: return false;
  }
}

// Attribute values as text, from a file's data set or an item nested in it.
struct Attributes {
  gdcm::StringFilter filter;

  std::optional<std::string> text(const gdcm::DataSet* ds, uint16_t group, uint16_t element) const {
    if (!ds) return std::nullopt;
    const gdcm::Tag tag(group, element);
    if (!ds->FindDataElement(tag)) return std::nullopt;
    const gdcm::DataElement& de = ds->GetDataElement(tag);
    if (de.IsEmpty()) return std::nullopt;
    std::string value(trim(filter.ToString(de)));
    while (!value.empty() && value.back() == '\0') value.pop_back();
    return std::string(trim(value));
  }
  // Backslash-separated numbers; nullopt unless there are exactly `count`.
  std::optional<std::vector<double>> numbers(const gdcm::DataSet* ds, uint16_t group, uint16_t element,
                                             size_t count) const {
    const std::optional<std::string> value = text(ds, group, element);
    if (!value) return std::nullopt;
    std::vector<double> out;
    std::string_view rest = *value;
    while (true) {
      const size_t cut = rest.find('\\');
      const std::optional<double> x = parse_double(trim(rest.substr(0, cut)));
      if (!x) return std::nullopt;
      out.push_back(*x);
      if (cut == std::string_view::npos) break;
      rest = rest.substr(cut + 1);
    }
    if (out.size() != count) return std::nullopt;
    return out;
  }
  std::optional<double> number(const gdcm::DataSet* ds, uint16_t group, uint16_t element) const {
    const auto v = numbers(ds, group, element, 1);
    return v ? std::optional<double>((*v)[0]) : std::nullopt;
  }
};

gdcm::SmartPointer<gdcm::SequenceOfItems> sequence(const gdcm::DataSet* ds, uint16_t group, uint16_t element) {
  if (!ds) return nullptr;
  const gdcm::Tag tag(group, element);
  if (!ds->FindDataElement(tag)) return nullptr;
  return ds->GetDataElement(tag).GetValueAsSQ();
}

// Item `index` (0-based) of a sequence, or null.
const gdcm::DataSet* item(const gdcm::SmartPointer<gdcm::SequenceOfItems>& sq, size_t index) {
  if (!sq || index >= sq->GetNumberOfItems()) return nullptr;
  return &sq->GetItem(index + 1).GetNestedDataSet();  // GDCM counts items from 1
}

// A functional-group macro of an enhanced multi-frame file: the frame's own, else the shared one.
const gdcm::DataSet* macro(const gdcm::DataSet* per_frame, const gdcm::DataSet* shared, uint16_t group,
                           uint16_t element) {
  if (const gdcm::DataSet* m = item(sequence(per_frame, group, element), 0)) return m;
  return item(sequence(shared, group, element), 0);
}

void set_geometry(DicomImage& image, const Attributes& a, const gdcm::DataSet* position_ds,
                  const gdcm::DataSet* orientation_ds, const gdcm::DataSet* measures_ds) {
  if (const auto p = a.numbers(position_ds, 0x0020, 0x0032, 3)) image.position = glm::dvec3((*p)[0], (*p)[1], (*p)[2]);
  if (const auto o = a.numbers(orientation_ds, 0x0020, 0x0037, 6))
    image.orientation = std::array<double, 6>{(*o)[0], (*o)[1], (*o)[2], (*o)[3], (*o)[4], (*o)[5]};
  if (const auto s = a.numbers(measures_ds, 0x0028, 0x0030, 2)) image.pixel_spacing = glm::dvec2((*s)[0], (*s)[1]);
  const std::optional<double> between = a.number(measures_ds, 0x0018, 0x0088);
  const std::optional<double> thickness = a.number(measures_ds, 0x0018, 0x0050);
  image.slice_spacing = between && *between > 0 ? *between : thickness.value_or(0.0);
}

void set_rescale(DicomImage& image, const Attributes& a, const gdcm::DataSet* ds) {
  if (const auto s = a.number(ds, 0x0028, 0x1053)) image.slope = *s;
  if (const auto i = a.number(ds, 0x0028, 0x1052)) image.intercept = *i;
}

int int_field(const Attributes& a, const gdcm::DataSet& ds, uint16_t group, uint16_t element, int fallback,
              const std::string& source, const char* name) {
  const std::optional<std::string> value = a.text(&ds, group, element);
  if (!value) return fallback;
  const std::optional<int64_t> n = parse_int(*value);
  if (!n || *n < 0 || *n > 1 << 24) throw_bad_input(source, std::string(name) + " " + quote(*value) + " is not a valid count");
  return int(*n);
}

// Why a parsed file is not an image, or "" when it is one.
std::string not_an_image(const gdcm::File& file) {
  Attributes a;
  a.filter.SetFile(file);
  const gdcm::DataSet& ds = file.GetDataSet();
  if (!ds.FindDataElement(gdcm::Tag(0x0028, 0x0010)) || !ds.FindDataElement(gdcm::Tag(0x0028, 0x0011))) {
    const std::string modality = a.text(&ds, 0x0008, 0x0060).value_or("");
    return "DICOM file without an image (no Rows/Columns" + (modality.empty() ? "" : ", modality " + quote(modality)) +
           ")";
  }
  return "";
}

std::string transfer_syntax_name(const gdcm::TransferSyntax& ts) {
  const char* name = gdcm::TransferSyntax::GetTSString(ts);
  return name ? name : "?";
}

// Every image the file holds: one, or one per frame.
std::vector<DicomImage> images_of(const gdcm::File& file, const std::string& source) {
  Attributes a;
  a.filter.SetFile(file);
  const gdcm::DataSet& ds = file.GetDataSet();

  const gdcm::TransferSyntax ts = file.GetHeader().GetDataSetTransferSyntax();
  if (!decodable(ts)) {
    const std::string uid = a.text(&file.GetHeader(), 0x0002, 0x0010).value_or("");
    throw_bad_input(source, "unsupported transfer syntax " + quote(uid.empty() ? transfer_syntax_name(ts) : uid) +
                                "; lamina decodes uncompressed, deflate, RLE, JPEG, JPEG-LS and JPEG 2000");
  }

  DicomImage base;
  base.file = source;
  base.series_uid = a.text(&ds, 0x0020, 0x000e).value_or("");
  base.series_description = a.text(&ds, 0x0008, 0x103e).value_or("");
  base.series_number = a.text(&ds, 0x0020, 0x0011).value_or("");
  base.modality = a.text(&ds, 0x0008, 0x0060).value_or("");
  base.rows = int_field(a, ds, 0x0028, 0x0010, 0, source, "Rows");
  base.columns = int_field(a, ds, 0x0028, 0x0011, 0, source, "Columns");
  base.samples_per_pixel = int_field(a, ds, 0x0028, 0x0002, 1, source, "SamplesPerPixel");
  base.bits_allocated = int_field(a, ds, 0x0028, 0x0100, 16, source, "BitsAllocated");
  base.bits_stored = int_field(a, ds, 0x0028, 0x0101, base.bits_allocated, source, "BitsStored");
  base.high_bit = int_field(a, ds, 0x0028, 0x0102, base.bits_stored - 1, source, "HighBit");
  base.is_signed = int_field(a, ds, 0x0028, 0x0103, 0, source, "PixelRepresentation") == 1;
  set_geometry(base, a, &ds, &ds, &ds);
  set_rescale(base, a, &ds);
  // RT dose stores its scale apart from the rescale attributes.
  if (base.modality == "RTDOSE")
    if (const auto scaling = a.number(&ds, 0x3004, 0x000e)) base.slope = *scaling;
  const int frames = std::max(1, int_field(a, ds, 0x0028, 0x0008, 1, source, "NumberOfFrames"));
  base.frames_in_file = frames;

  std::vector<DicomImage> images;
  const auto per_frame = sequence(&ds, 0x5200, 0x9230);
  const gdcm::DataSet* shared = item(sequence(&ds, 0x5200, 0x9229), 0);
  const auto offsets = frames > 1 ? a.numbers(&ds, 0x3004, 0x000c, size_t(frames)) : std::nullopt;
  for (int f = 0; f < frames; ++f) {
    DicomImage image = base;
    image.frame = f;
    if (per_frame || shared) {
      // Enhanced multi-frame: each frame's plane, pixel measures and rescale from its functional groups.
      const gdcm::DataSet* own = item(per_frame, size_t(f));
      if (!own && per_frame) throw_bad_input(source, "frame " + std::to_string(f + 1) + " has no functional group item");
      const gdcm::DataSet* position = macro(own, shared, 0x0020, 0x9113);
      const gdcm::DataSet* orientation = macro(own, shared, 0x0020, 0x9116);
      const gdcm::DataSet* measures = macro(own, shared, 0x0028, 0x9110);
      if (position) image.position.reset();
      if (orientation) image.orientation.reset();
      set_geometry(image, a, position ? position : &ds, orientation ? orientation : &ds, measures ? measures : &ds);
      if (const gdcm::DataSet* value = macro(own, shared, 0x0028, 0x9145)) set_rescale(image, a, value);
    } else if (frames > 1) {
      // Legacy multi-frame: RT dose gives each frame's offset along the normal; others a fixed spacing.
      if (!base.position || !base.orientation)
        throw_bad_input(source, std::to_string(frames) + " frames without ImagePositionPatient and "
                                "ImageOrientationPatient cannot be placed");
      const auto& o = *base.orientation;
      const glm::dvec3 normal = glm::cross(glm::dvec3(o[0], o[1], o[2]), glm::dvec3(o[3], o[4], o[5]));
      double offset = 0;
      if (offsets) {
        offset = (*offsets)[size_t(f)];
      } else if (const auto between = a.number(&ds, 0x0018, 0x0088); between && *between > 0) {
        offset = *between * f;
      } else {
        throw_bad_input(source, std::to_string(frames) + " frames without per-frame positions "
                                "(no functional groups, GridFrameOffsetVector or SpacingBetweenSlices)");
      }
      image.position = *base.position + offset * normal;
    }
    images.push_back(std::move(image));
  }
  return images;
}

bool has_dicom_magic(std::string_view bytes) { return bytes.size() >= 132 && bytes.substr(128, 4) == "DICM"; }

// The images of one file's bytes; `skip` set means a file that is no DICOM
// image is skipped (with its reason) instead of refused.
std::vector<DicomImage> images_of_stream(std::istream& in, bool magic, const std::string& source, std::string* skip) {
  gdcm::Reader reader;
  reader.SetStream(in);
  if (!reader.ReadUpToTag(kPixelData)) {  // the header: everything before the pixel data
    if (skip && !magic) {
      *skip = source + ": not a DICOM file";
      return {};
    }
    throw_bad_input(source, magic ? "damaged or truncated DICOM file (GDCM cannot parse its header)"
                                  : "not a DICOM file (no DICM preamble and GDCM cannot parse it)");
  }
  const std::string why = not_an_image(reader.GetFile());
  if (!why.empty()) {
    if (skip) {
      *skip = source + ": " + why;
      return {};
    }
    throw_bad_input(source, why);
  }
  return images_of(reader.GetFile(), source);
}

std::vector<DicomImage> images_of_bytes(std::istream& in, bool magic, const std::string& source, std::string* skip) {
  return guarded(source, [&] { return images_of_stream(in, magic, source, skip); });
}

// The decoded pixels of a whole file. The image is described to GDCM from the
// header lamina checked, so only GDCM's codecs run (its ImageReader derives
// geometry of its own, and Debian's build keeps asserts that abort on odd files).
std::string decode_pixels(std::istream& in, const DicomImage& image, uint64_t max_bytes) {
  const uint64_t samples = uint64_t(image.columns) * uint64_t(image.rows) * uint64_t(image.frames_in_file);
  const uint64_t expected = image.bits_allocated == 1 ? (samples + 7) / 8 : samples * uint64_t(image.bits_allocated / 8);
  if (expected > max_bytes)
    throw_bad_input(image.file, "pixel data of " + std::to_string(expected) + " bytes exceeds the limit of " +
                                    std::to_string(max_bytes));
  gdcm::Reader reader;
  reader.SetStream(in);
  if (!reader.Read()) throw_bad_input(image.file, "damaged or truncated DICOM file (GDCM cannot read it)");
  const gdcm::File& file = reader.GetFile();
  const gdcm::DataSet& ds = file.GetDataSet();
  if (!ds.FindDataElement(kPixelData) || ds.GetDataElement(kPixelData).IsEmpty())
    throw_bad_input(image.file, "no pixel data (7FE0,0010)");
  Attributes a;
  a.filter.SetFile(file);
  const std::string photometric = a.text(&ds, 0x0028, 0x0004).value_or("MONOCHROME2");

  gdcm::Image pixmap;
  pixmap.SetNumberOfDimensions(image.frames_in_file > 1 ? 3 : 2);
  pixmap.SetDimension(0, unsigned(image.columns));
  pixmap.SetDimension(1, unsigned(image.rows));
  if (image.frames_in_file > 1) pixmap.SetDimension(2, unsigned(image.frames_in_file));
  pixmap.SetPixelFormat(gdcm::PixelFormat(1, uint8_t(image.bits_allocated), uint8_t(image.bits_stored),
                                          uint8_t(image.high_bit), image.is_signed ? 1 : 0));
  const gdcm::PhotometricInterpretation::PIType pi = gdcm::PhotometricInterpretation::GetPIType(photometric.c_str());
  pixmap.SetPhotometricInterpretation(pi == gdcm::PhotometricInterpretation::UNKNOWN
                                          ? gdcm::PhotometricInterpretation::MONOCHROME2
                                          : pi);
  const gdcm::TransferSyntax ts = file.GetHeader().GetDataSetTransferSyntax();
  pixmap.SetTransferSyntax(ts);
  pixmap.SetDataElement(ds.GetDataElement(kPixelData));
  const uint64_t length = pixmap.GetBufferLength();
  if (length < expected || length > expected + 64)
    throw_bad_input(image.file, "decoded pixel data of " + std::to_string(length) + " bytes does not fit the header (" +
                                    std::to_string(expected) + " bytes)");
  std::string pixels(size_t(length), '\0');
  bool decoded = false;
  {
    const QuietStderr quiet;
    decoded = pixmap.GetBuffer(pixels.data());
  }
  if (!decoded)
    throw_bad_input(image.file, "GDCM cannot decode the pixel data (" + transfer_syntax_name(ts) +
                                    "): damaged or truncated");
  // GDCM swaps big-endian pixel data as 16-bit words; 32-bit samples still need their halves exchanged.
  if (ts.GetSwapCode() == gdcm::SwapCode::BigEndian && image.bits_allocated == 32)
    for (size_t at = 0; at + 4 <= pixels.size(); at += 4) {
      std::swap(pixels[at], pixels[at + 2]);
      std::swap(pixels[at + 1], pixels[at + 3]);
    }
  return pixels;
}

using Opener = std::function<std::unique_ptr<std::istream>(const std::string&)>;

// Pixels by file, decoded once per file (a multi-frame file serves all its frames).
class PixelCache {
 public:
  PixelCache(Opener open, uint64_t max_bytes) : open_(std::move(open)), max_bytes_(max_bytes) {}
  std::string_view operator()(const DicomImage& image) {
    if (image.file != file_) {
      file_ = image.file;
      pixels_.clear();
      const std::unique_ptr<std::istream> in = open_(image.file);
      pixels_ = guarded(image.file, [&] { return decode_pixels(*in, image, max_bytes_); });
    }
    return pixels_;
  }

 private:
  Opener open_;
  uint64_t max_bytes_;
  std::string file_;
  std::string pixels_;
};

std::unique_ptr<std::istream> open_file(const std::string& path) {
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*in) throw_bad_input(path, "cannot open the file");
  return in;
}

bool file_has_magic(const std::string& path) { return has_dicom_magic(read_file_range(path, 0, 132)); }

Volume assemble(const DicomScan& scan, const std::string& source, const DicomParams& params, Opener open) {
  if (scan.series.empty())
    throw_bad_input(source, scan.skipped.empty() ? std::string("no files")
                                                 : "no DICOM images (" + scan.skipped.front() +
                                                       (scan.skipped.size() > 1 ? ", ..." : "") + ")");
  const DicomSeries& series = choose_dicom_series(scan.series, params.series, source);
  PixelCache cache(std::move(open), params.assemble.max_bytes);
  Volume volume = assemble_dicom_series(
      series, source, [&](const DicomImage& image) { return cache(image); }, params.assemble);
  if (!scan.skipped.empty())
    volume.notes.push_back("skipped " + std::to_string(scan.skipped.size()) + " files that are no DICOM images, e.g. " +
                           scan.skipped.front());
  if (scan.series.size() > 1)
    volume.notes.push_back("series " + quote(series.uid, 64) + " of " + std::to_string(scan.series.size()));
  return volume;
}

}  // namespace

bool is_dicom_path(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  if (lower(path).ends_with(".dcm")) return true;
  return fs::is_regular_file(path, ec) && file_has_magic(path);
}

DicomScan scan_dicom(const std::string& path) {
  DicomScan scan;
  std::vector<DicomImage> images;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<std::string> files;
    for (const fs::directory_entry& entry : fs::directory_iterator(path, ec))
      if (entry.is_regular_file(ec)) files.push_back(entry.path().string());
    if (ec) throw_bad_input(path, "cannot list the folder (" + ec.message() + ")");
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      const std::string name = fs::path(file).filename().string();
      if (name == "DICOMDIR" || name.starts_with(".")) {
        scan.skipped.push_back(file + ": " + (name == "DICOMDIR" ? "a DICOMDIR index" : "a hidden file"));
        continue;
      }
      std::string skip;
      const bool magic = file_has_magic(file);
      const std::unique_ptr<std::istream> in = open_file(file);
      std::vector<DicomImage> found = images_of_bytes(*in, magic, file, &skip);
      if (!skip.empty()) scan.skipped.push_back(skip);
      for (DicomImage& image : found) images.push_back(std::move(image));
    }
  } else {
    const bool magic = file_has_magic(path);  // also refuses a missing or special file
    const std::unique_ptr<std::istream> in = open_file(path);
    images = images_of_bytes(*in, magic, path, nullptr);
  }
  scan.series = group_dicom_series(std::move(images));
  return scan;
}

Volume read_dicom(const std::string& path, const DicomParams& params) {
  return assemble(scan_dicom(path), path, params, open_file);
}

Volume read_dicom_memory(const std::vector<std::pair<std::string, std::string_view>>& files, const std::string& source,
                         const DicomParams& params) {
  DicomScan scan;
  std::vector<DicomImage> images;
  std::map<std::string, std::string_view> bytes_of;
  for (const auto& [name, bytes] : files) {
    bytes_of[name] = bytes;
    std::istringstream in{std::string(bytes)};
    std::string skip;
    std::vector<DicomImage> found = images_of_bytes(in, has_dicom_magic(bytes), name, &skip);
    if (!skip.empty()) scan.skipped.push_back(skip);
    for (DicomImage& image : found) images.push_back(std::move(image));
  }
  scan.series = group_dicom_series(std::move(images));
  return assemble(scan, source, params, [&](const std::string& name) -> std::unique_ptr<std::istream> {
    return std::make_unique<std::istringstream>(std::string(bytes_of.at(name)));
  });
}

}  // namespace lamina
