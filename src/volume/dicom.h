// DICOM through GDCM: a folder of slice files or one (multi-frame) file is
// read into the headers of its images, grouped into series and assembled into
// a volume by dicom_series.h.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lamina/volume/dicom_series.h"
#include "lamina/volume/readers.h"

namespace lamina {

struct DicomParams {
  std::string series;           // --series: a position in the list (1-based) or a SeriesInstanceUID
  DicomAssembleParams assemble;
};

// What a folder (or one file) holds: its series, and the files that are no images.
struct DicomScan {
  std::vector<DicomSeries> series;
  std::vector<std::string> skipped;  // "FILE: why" for each file that is not a DICOM image
};

// True for a folder, or a file with DICOM's "DICM" preamble or a .dcm name.
bool is_dicom_path(const std::string& path);

// The headers of every image under `path` (a folder, not recursive, or one
// file). In a folder, files that are not DICOM or hold no image are skipped;
// a file given directly must be an image. Throws a bad-input error naming the
// file for a damaged DICOM file or an unsupported transfer syntax.
DicomScan scan_dicom(const std::string& path);

// The series `params.series` chooses (dicom_series.h), with its pixels decoded.
Volume read_dicom(const std::string& path, const DicomParams& params = {});

// The same on files already in memory, each (name, bytes), with no disk
// access: the fuzzer's entry. Bytes that are not DICOM images are skipped;
// `source` names the whole in messages.
Volume read_dicom_memory(const std::vector<std::pair<std::string, std::string_view>>& files,
                         const std::string& source, const DicomParams& params = {});

}  // namespace lamina
