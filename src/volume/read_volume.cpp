// Reader dispatch by file name.
#include "common/error.h"
#include "volume/dicom.h"
#include "volume/reader_support.h"
#include "volume/readers.h"

namespace lamina {

Volume read_volume(const std::string& path, const std::optional<RawParams>& raw, const std::string& dicom_series) {
  if (raw) return read_raw(path, *raw);
  const std::string name = detail::lower(path);
  if (name.ends_with(".nrrd") || name.ends_with(".nhdr")) return read_nrrd(path);
  if (name.ends_with(".nii") || name.ends_with(".nii.gz")) return read_nifti(path);
  if (name.ends_with(".vti")) return read_vti(path);
  if (is_dicom_path(path)) {
    DicomParams params;
    params.series = dicom_series;
    return read_dicom(path, params);
  }
  throw_bad_input(path, "unknown volume format (expected .nrrd, .nhdr, .nii, .nii.gz, .vti, DICOM, or raw parameters)");
}

}  // namespace lamina
