// lamina info VOLUME: what the reader found, as text or one JSON line.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "lamina/cli/commands.h"
#include "lamina/common/quote.h"
#include "lamina/volume/dicom.h"
#include "lamina/volume/histogram.h"

namespace lamina::cli {

namespace {
nlohmann::json vec_json(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// A DICOM folder's series: what --series chooses from.
nlohmann::json series_json(const DicomScan& scan) {
  nlohmann::json list = nlohmann::json::array();
  for (size_t s = 0; s < scan.series.size(); ++s) {
    const DicomSeries& series = scan.series[s];
    const DicomImage& first = series.images.front();
    list.push_back({{"index", s + 1},
                    {"uid", series.uid},
                    {"number", series.number},
                    {"description", series.description},
                    {"modality", series.modality},
                    {"dims", {first.columns, first.rows, series.images.size()}},
                    {"slices", series.images.size()}});
  }
  return list;
}
}  // namespace

int info_command(const std::vector<std::string>& args) {
  std::string path;
  bool json = false;
  RawFlags raw;
  ArrayFlags array;
  FlagParser parser("lamina info");
  parser.positional("VOLUME", &path, true,
                    "volume file (.nrrd, .nhdr, .nii, .nii.gz, .vti, .pvti, .vtk, raw), DICOM folder or file, or phantom:NAME");
  parser.flag("json", &json, "one JSON line instead of text");
  add_raw_flags(parser, raw);
  add_array_flags(parser, array);
  if (!parser.parse(args)) return 0;
  const std::optional<RawParams> raw_given = raw_params(parser, raw);
  // A DICOM folder lists its series; with several and no --series that list is the answer.
  std::optional<DicomScan> scan;
  if (!raw_given && !path.starts_with("phantom:") && is_dicom_path(path)) scan = scan_dicom(path);
  if (scan && scan->series.size() > 1 && raw.series.empty()) {
    if (json) {
      std::cout << nlohmann::json{{"file", path}, {"series", series_json(*scan)}}.dump() << "\n";
      return 0;
    }
    std::printf("file        %s\n", path.c_str());
    for (size_t s = 0; s < scan->series.size(); ++s)
      std::printf("series      %s\n", describe_dicom_series(scan->series[s], s + 1).c_str());
    std::printf("            (choose one with --series N or UID)\n");
    return 0;
  }
  ReadParams read = read_params(array, raw);
  // A chunked file too large for memory is read in blocks of chunks, never whole.
  read.chunked_reading = ReadParams::ChunkedReading::when_large;
  const Volume volume = load_volume_argument(path, raw_given, read);
  const ValueRange range = data_range(volume);
  const Histogram histogram = make_histogram(volume, {.bins = 64});

  // Histogram summary: the mean and the value below which each fraction of voxels lies.
  double mean = 0;
  uint64_t total = 0;
  for (size_t b = 0; b < histogram.counts.size(); ++b) {
    mean += histogram.bin_center(b) * double(histogram.counts[b]);
    total += histogram.counts[b];
  }
  mean /= double(std::max<uint64_t>(total, 1));
  auto percentile = [&](double fraction) {
    uint64_t running = 0;
    for (size_t b = 0; b < histogram.counts.size(); ++b) {
      running += histogram.counts[b];
      if (double(running) >= fraction * double(total)) return histogram.bin_center(b);
    }
    return range.max;
  };

  nlohmann::json info = {
      {"file", volume.source},
      {"dims", {volume.dims.x, volume.dims.y, volume.dims.z}},
      {"spacing", vec_json(volume.spacing)},
      {"origin", vec_json(volume.origin)},
      {"directions", {vec_json(volume.direction[0]), vec_json(volume.direction[1]), vec_json(volume.direction[2])}},
      {"type", std::string(to_string(volume.type))},
      {"stored_range", {volume.stored_range.min, volume.stored_range.max}},
      {"rescale", {{"slope", volume.rescale_slope}, {"intercept", volume.rescale_intercept}}},
      {"data_range", {range.min, range.max}},
      {"histogram", {{"mean", mean}, {"p5", percentile(0.05)}, {"p50", percentile(0.5)}, {"p95", percentile(0.95)},
                     {"bins", histogram.counts}}},
      {"notes", volume.notes},
  };
  if (!volume.arrays.empty()) {
    nlohmann::json arrays = nlohmann::json::array();
    for (const VolumeArray& a : volume.arrays)
      arrays.push_back({{"name", a.name}, {"centering", a.centering}, {"type", a.type}, {"components", a.components}});
    info["arrays"] = arrays;
    info["array"] = volume.array;
  }
  if (scan) info["series"] = series_json(*scan);
  if (json) {
    std::cout << info.dump() << "\n";
    return 0;
  }
  std::printf("file        %s\n", volume.source.c_str());
  std::printf("dims        %d x %d x %d (%lld voxels)\n", volume.dims.x, volume.dims.y, volume.dims.z,
              static_cast<long long>(volume.voxel_count()));
  std::printf("spacing     %g, %g, %g\n", volume.spacing.x, volume.spacing.y, volume.spacing.z);
  std::printf("origin      %g, %g, %g (box corner)\n", volume.origin.x, volume.origin.y, volume.origin.z);
  for (int a = 0; a < 3; ++a)
    std::printf("direction %c %g, %g, %g\n", "ijk"[a], volume.direction[a].x, volume.direction[a].y,
                volume.direction[a].z);
  for (const VolumeArray& a : volume.arrays)
    std::printf("array       %s (%s data, %s, %d component%s)\n", quote(a.name).c_str(), a.centering.c_str(),
                escape_for_message(a.type).c_str(), a.components, a.components == 1 ? "" : "s");
  if (!volume.arrays.empty()) std::printf("read        %s\n", escape_for_message(volume.array).c_str());
  std::printf("type        %s\n", std::string(to_string(volume.type)).c_str());
  std::printf("stored      %g .. %g\n", volume.stored_range.min, volume.stored_range.max);
  std::printf("rescale     data = %g * stored + %g\n", volume.rescale_slope, volume.rescale_intercept);
  std::printf("data range  %g .. %g\n", range.min, range.max);
  std::printf("histogram   mean %g, 5%% %g, median %g, 95%% %g\n", mean, percentile(0.05), percentile(0.5),
              percentile(0.95));
  if (scan)
    for (size_t s = 0; s < scan->series.size(); ++s)
      std::printf("series      %s\n", describe_dicom_series(scan->series[s], s + 1).c_str());
  for (const auto& note : volume.notes) std::printf("note        %s\n", note.c_str());
  return 0;
}

}  // namespace lamina::cli
