#include "lamina/volume/dicom_series.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <glm/geometric.hpp>
#include <map>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"

namespace lamina {

namespace {

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

std::string vector_text(const glm::dvec3& v) {
  char text[96];
  std::snprintf(text, sizeof(text), "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return text;
}

// The file, and the frame where the file holds several.
std::string image_name(const DicomImage& image) {
  return image.frames_in_file > 1 ? image.file + " frame " + std::to_string(image.frame + 1) : image.file;
}

double series_number_value(const std::string& text) {
  const std::optional<double> n = detail::parse_double(detail::trim(text));
  return n && std::isfinite(*n) ? *n : std::numeric_limits<double>::infinity();
}

VoxelType voxel_type_of(const DicomImage& image, const std::string& source) {
  switch (image.bits_allocated) {
    case 1:
    case 8: return image.is_signed && image.bits_allocated == 8 ? VoxelType::i8 : VoxelType::u8;
    case 16: return image.is_signed ? VoxelType::i16 : VoxelType::u16;
    case 32: return image.is_signed ? VoxelType::i32 : VoxelType::u32;
    default:
      throw_bad_input(source, "BitsAllocated " + std::to_string(image.bits_allocated) +
                                  " is not supported (1, 8, 16 or 32)");
  }
}

// Every image of a series must share what makes it one grid; the first names the rule.
void check_consistent(const DicomSeries& series, const DicomAssembleParams& params) {
  const DicomImage& first = series.images.front();
  for (const DicomImage& image : series.images) {
    const std::string name = image_name(image);
    if (image.samples_per_pixel != 1)
      throw_bad_input(name, "SamplesPerPixel " + std::to_string(image.samples_per_pixel) +
                                " (colour) is not supported; lamina reads one scalar per pixel");
    if (image.columns <= 0 || image.rows <= 0)
      throw_bad_input(name, "image size " + std::to_string(image.columns) + "x" + std::to_string(image.rows) +
                                " must be positive");
    voxel_type_of(image, name);
    if (image.frames_in_file < 1 || image.frame < 0 || image.frame >= image.frames_in_file)
      throw_bad_input(name, "frame " + std::to_string(image.frame + 1) + " of " + std::to_string(image.frames_in_file) +
                                " frames does not exist");
    if (image.bits_stored < 1 || image.bits_stored > image.bits_allocated || image.high_bit < image.bits_stored - 1 ||
        image.high_bit >= image.bits_allocated)
      throw_bad_input(name, "BitsStored " + std::to_string(image.bits_stored) + " / HighBit " +
                                std::to_string(image.high_bit) + " do not fit BitsAllocated " +
                                std::to_string(image.bits_allocated));
    if (!std::isfinite(image.slope) || !std::isfinite(image.intercept) || image.slope == 0)
      throw_bad_input(name, "rescale slope " + number_text(image.slope) + " / intercept " +
                                number_text(image.intercept) + " must be finite, the slope non-zero");
    if (&image == &first) continue;
    const std::string versus = " differs from " + image_name(first);
    if (image.columns != first.columns || image.rows != first.rows)
      throw_bad_input(name, "image size " + std::to_string(image.columns) + "x" + std::to_string(image.rows) + versus +
                                " (" + std::to_string(first.columns) + "x" + std::to_string(first.rows) +
                                "): mixed sizes in one series");
    if (image.bits_allocated != first.bits_allocated || image.bits_stored != first.bits_stored ||
        image.high_bit != first.high_bit || image.is_signed != first.is_signed)
      throw_bad_input(name, "pixel format" + versus + ": mixed pixel formats in one series");
    if (image.orientation.has_value() != first.orientation.has_value() ||
        image.position.has_value() != first.position.has_value())
      throw_bad_input(name, "position or orientation present in one image and not in " + image_name(first));
    if (image.orientation) {
      for (int c = 0; c < 6; ++c)
        if (std::abs((*image.orientation)[c] - (*first.orientation)[c]) > params.orientation_tolerance)
          throw_bad_input(name, "ImageOrientationPatient" + versus + ": mixed orientations in one series (localizers?)");
    }
    if (image.pixel_spacing.has_value() != first.pixel_spacing.has_value() ||
        (image.pixel_spacing && glm::length(*image.pixel_spacing - *first.pixel_spacing) >
                                    params.orientation_tolerance * std::max(1.0, glm::length(*first.pixel_spacing))))
      throw_bad_input(name, "PixelSpacing" + versus + ": mixed pixel spacings in one series");
  }
}

// Row and column directions from ImageOrientationPatient, checked to be unit and perpendicular.
std::pair<glm::dvec3, glm::dvec3> image_axes(const DicomImage& image) {
  if (!image.orientation) return {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0)};
  const auto& o = *image.orientation;
  const glm::dvec3 row(o[0], o[1], o[2]), column(o[3], o[4], o[5]);
  const double lr = glm::length(row), lc = glm::length(column);
  if (!std::isfinite(lr) || !std::isfinite(lc) || std::abs(lr - 1) > 1e-3 || std::abs(lc - 1) > 1e-3 ||
      std::abs(glm::dot(row, column)) > 1e-3)
    throw_bad_input(image_name(image), "ImageOrientationPatient " + vector_text(row) + " " + vector_text(column) +
                                           " is not two perpendicular unit vectors");
  const glm::dvec3 r = row / lr;
  // Gram-Schmidt removes the rounding of the written decimals, so the frame is orthonormal.
  const glm::dvec3 c = glm::normalize(column / lc - glm::dot(column / lc, r) * r);
  return {r, c};
}

// Converts one frame's samples into the volume's slice k: BitsStored bits at
// HighBit, sign-extended where signed; data values as f32 when `as_data`.
void store_slice(Volume& volume, int64_t k, const DicomImage& image, std::string_view pixels, bool as_data) {
  const int64_t count = int64_t(image.columns) * image.rows;
  const int bits = image.bits_allocated;
  const uint64_t frame_bytes = bits == 1 ? (uint64_t(count) * image.frames_in_file + 7) / 8
                                         : uint64_t(count) * (bits / 8) * image.frames_in_file;
  if (pixels.size() < frame_bytes)
    throw_bad_input(image_name(image), "pixel data holds " + std::to_string(pixels.size()) + " bytes, the header promises " +
                                           std::to_string(frame_bytes) + " (" + std::to_string(image.frames_in_file) +
                                           " frames of " + std::to_string(image.columns) + "x" +
                                           std::to_string(image.rows) + ")");
  const int shift = image.high_bit + 1 - image.bits_stored;
  const uint64_t mask = image.bits_stored >= 32 ? 0xffffffffull : (uint64_t(1) << image.bits_stored) - 1;
  const uint64_t sign = uint64_t(1) << (image.bits_stored - 1);
  const size_t out_size = voxel_size(volume.type);
  uint8_t* out = volume.voxels.data() + size_t(k) * size_t(count) * out_size;
  const auto* in = reinterpret_cast<const uint8_t*>(pixels.data());
  const int64_t first = int64_t(image.frame) * count;
  for (int64_t n = 0; n < count; ++n) {
    uint64_t raw = 0;
    const int64_t at = first + n;
    if (bits == 1) {
      raw = (in[at / 8] >> (at % 8)) & 1;  // DICOM packs bit images least significant bit first
    } else {
      std::memcpy(&raw, in + at * (bits / 8), size_t(bits / 8));  // little-endian host: the low bytes
    }
    const uint64_t bits_value = (raw >> shift) & mask;
    const int64_t value = image.is_signed && (bits_value & sign) ? int64_t(bits_value) - int64_t(mask) - 1
                                                                 : int64_t(bits_value);
    if (as_data) {
      const float data = float(image.slope * double(value) + image.intercept);
      std::memcpy(out + n * 4, &data, 4);
    } else {
      switch (volume.type) {
        case VoxelType::u8: out[n] = uint8_t(value); break;
        case VoxelType::i8: out[n] = uint8_t(int8_t(value)); break;
        case VoxelType::u16: { const uint16_t v = uint16_t(value); std::memcpy(out + n * 2, &v, 2); break; }
        case VoxelType::i16: { const int16_t v = int16_t(value); std::memcpy(out + n * 2, &v, 2); break; }
        case VoxelType::u32: { const uint32_t v = uint32_t(value); std::memcpy(out + n * 4, &v, 4); break; }
        case VoxelType::i32: { const int32_t v = int32_t(value); std::memcpy(out + n * 4, &v, 4); break; }
        case VoxelType::f32: { const float v = float(value); std::memcpy(out + n * 4, &v, 4); break; }
      }
    }
  }
}

}  // namespace

std::vector<DicomSeries> group_dicom_series(std::vector<DicomImage> images) {
  std::map<std::string, DicomSeries> by_uid;
  for (DicomImage& image : images) {
    DicomSeries& series = by_uid[image.series_uid];
    if (series.images.empty()) {
      series.uid = image.series_uid;
      series.description = image.series_description;
      series.number = image.series_number;
      series.modality = image.modality;
    }
    series.images.push_back(std::move(image));
  }
  std::vector<DicomSeries> list;
  for (auto& [uid, series] : by_uid) list.push_back(std::move(series));
  std::stable_sort(list.begin(), list.end(), [](const DicomSeries& a, const DicomSeries& b) {
    return series_number_value(a.number) < series_number_value(b.number);
  });
  return list;
}

std::string describe_dicom_series(const DicomSeries& series, size_t index) {
  const DicomImage& first = series.images.front();
  return std::to_string(index) + ": " + (series.modality.empty() ? "?" : series.modality) + " " +
         quote(series.description, 40) + " " + std::to_string(first.columns) + "x" + std::to_string(first.rows) + ", " +
         std::to_string(series.images.size()) + (series.images.size() == 1 ? " image" : " images") + ", UID " +
         (series.uid.empty() ? std::string("(none)") : quote(series.uid, 64));
}

const DicomSeries& choose_dicom_series(const std::vector<DicomSeries>& series, const std::string& choice,
                                       const std::string& source) {
  if (series.empty()) throw_bad_input(source, "no DICOM images");
  if (choice.empty()) {
    if (series.size() == 1) return series.front();
    std::string list;
    for (size_t s = 0; s < series.size(); ++s) list += (s ? "; " : "") + describe_dicom_series(series[s], s + 1);
    throw_bad_input(source, std::to_string(series.size()) + " series, choose one with --series N or UID: " + list);
  }
  for (const DicomSeries& s : series)
    if (s.uid == choice) return s;
  const std::optional<int64_t> n = detail::parse_int(choice);
  if (n && *n >= 1 && uint64_t(*n) <= series.size()) return series[size_t(*n - 1)];
  throw_usage("series", quote(choice) + " is neither a series number from 1 to " + std::to_string(series.size()) +
                              " nor a SeriesInstanceUID in " + source);
}

Volume assemble_dicom_series(const DicomSeries& series, const std::string& source, const DicomPixels& pixels,
                             const DicomAssembleParams& params) {
  if (series.images.empty()) throw_bad_input(source, "no DICOM images");
  check_consistent(series, params);
  const DicomImage& first = series.images.front();
  const auto [row, column] = image_axes(first);
  const glm::dvec3 normal = glm::cross(row, column);
  const size_t n = series.images.size();

  // Order by position along the normal; without positions only a lone image can be placed.
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::vector<double> depth(n, 0.0);
  Volume volume;
  volume.source = source;
  if (!first.position) {
    if (n > 1)
      throw_bad_input(image_name(first), "no ImagePositionPatient, so the " + std::to_string(n) +
                                             " images of the series cannot be ordered");
    volume.notes.push_back("no ImagePositionPatient: the image is placed at the origin");
  } else {
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3 p = *series.images[i].position;
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw_bad_input(image_name(series.images[i]), "ImagePositionPatient is not finite");
      depth[i] = glm::dot(p, normal);
    }
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return depth[a] < depth[b]; });
  }
  if (!first.orientation) volume.notes.push_back("no ImageOrientationPatient: axes taken as x and y");

  double slice_spacing = first.slice_spacing > 0 && std::isfinite(first.slice_spacing) ? first.slice_spacing : 1.0;
  if (n > 1) {
    std::vector<double> gaps(n - 1);
    for (size_t s = 0; s + 1 < n; ++s) gaps[s] = depth[order[s + 1]] - depth[order[s]];
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double slack = params.spacing_tolerance * median + 1e-3;
    for (size_t s = 0; s + 1 < n; ++s) {
      const DicomImage& a = series.images[order[s]];
      const DicomImage& b = series.images[order[s + 1]];
      if (gaps[s] <= 1e-3 + params.spacing_tolerance * std::abs(median))
        throw_bad_input(image_name(b), "duplicate position " + vector_text(*b.position) + ", also in " + image_name(a) +
                                           " (several images of one place: a 4-D or multi-echo series?)");
    }
    for (size_t s = 0; s + 1 < n; ++s) {
      const DicomImage& a = series.images[order[s]];
      const DicomImage& b = series.images[order[s + 1]];
      const std::string gap = "gap of " + number_text(gaps[s]) + " mm between " + image_name(a) + " and " +
                              image_name(b) + " (slices " + std::to_string(s + 1) + " and " + std::to_string(s + 2) +
                              ")";
      if (std::abs(gaps[s] - median) <= slack) continue;
      const double ratio = gaps[s] / median;
      if (ratio > 1.5 && std::abs(ratio - std::round(ratio)) * median <= slack)
        throw_bad_input(image_name(b), "missing slices: " + gap + " is " + number_text(std::round(ratio)) +
                                           " times the spacing " + number_text(median) + " mm (" +
                                           number_text(std::round(ratio) - 1) + " missing)");
      throw_bad_input(image_name(b), "uneven slice spacing: " + gap + ", the median gap is " + number_text(median) +
                                         " mm (tolerance " + number_text(100 * params.spacing_tolerance) + "%)");
    }
    // Positions must step along the normal: a sideways shift (gantry tilt) would shear the grid.
    const glm::dvec3 p0 = *series.images[order[0]].position;
    for (size_t s = 1; s < n; ++s) {
      const DicomImage& image = series.images[order[s]];
      const glm::dvec3 d = *image.position - p0;
      const glm::dvec3 sideways = d - glm::dot(d, normal) * normal;
      if (glm::length(sideways) > slack * double(s))
        throw_bad_input(image_name(image), "ImagePositionPatient " + vector_text(*image.position) +
                                               " is off the slice normal through " + image_name(series.images[order[0]]) +
                                               " by " + number_text(glm::length(sideways)) +
                                               " mm (gantry tilt or a sheared series is not supported)");
    }
    slice_spacing = (depth[order[n - 1]] - depth[order[0]]) / double(n - 1);
  }

  const glm::dvec2 pixel_spacing = first.pixel_spacing.value_or(glm::dvec2(1.0));
  if (!first.pixel_spacing) volume.notes.push_back("no PixelSpacing: 1 mm assumed");
  const glm::dvec3 spacing(pixel_spacing.y, pixel_spacing.x, slice_spacing);
  const bool uniform_rescale = std::all_of(series.images.begin(), series.images.end(), [&](const DicomImage& image) {
    return image.slope == first.slope && image.intercept == first.intercept;
  });
  const VoxelType type = uniform_rescale ? voxel_type_of(first, source) : VoxelType::f32;
  check_geometry(source, glm::i64vec3(first.columns, first.rows, int64_t(n)), spacing, type, params.max_bytes);

  volume.dims = glm::ivec3(first.columns, first.rows, int(n));
  volume.spacing = spacing;
  volume.direction = glm::dmat3(row, column, normal);
  volume.type = type;
  if (uniform_rescale) {
    volume.rescale_slope = first.slope;
    volume.rescale_intercept = first.intercept;
  } else {
    volume.notes.push_back("rescale differs between slices: data values stored as f32");
  }
  if (first.bits_allocated == 1) volume.notes.push_back("1-bit samples stored as u8");
  const glm::dvec3 first_sample = first.position ? *series.images[order[0]].position : glm::dvec3(0.0);
  volume.origin = first_sample - volume.direction * (0.5 * spacing);
  volume.voxels.resize(size_t(volume.voxel_count()) * voxel_size(type));
  for (size_t s = 0; s < n; ++s) {
    const DicomImage& image = series.images[order[s]];
    store_slice(volume, int64_t(s), image, pixels(image), !uniform_rescale);
  }
  update_stored_range(volume);
  return volume;
}

}  // namespace lamina
