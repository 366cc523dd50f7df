// Reader dispatch by file name.
#include "lamina/common/error.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/dicom.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"

namespace lamina {

Volume read_volume(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& params) {
  const detail::ReadProgressScope progress(params.progress);
  const std::string name = detail::lower(path);
  const bool vtk = name.ends_with(".vti") || name.ends_with(".pvti") || name.ends_with(".vtk");
  // The other formats hold one array: a choice of array is a mistake to report.
  if (!vtk && (!params.array.empty() || params.component != kMagnitude))
    throw_bad_input(path, "an array or component can be chosen in VTK files only (.vti, .pvti, .vtk)");
  if (raw) return read_raw(path, *raw, params);
  const bool chunked = is_chunked_path(path);
  if (!chunked && (params.level != 0 || params.channel >= 0 || params.time >= 0))
    throw_bad_input(path, "a level, channel or time point can be chosen in OME-Zarr and HDF5 files only");
  if (chunked) {
    std::shared_ptr<ChunkedVolume> volume = open_chunked_volume(path, params);
    const Volume& g = volume->geometry();
    if (reads_in_place(uint64_t(g.voxel_count()) * voxel_size(g.type), params))
      return read_chunked_in_place(std::move(volume), params);
    return read_chunked_whole(*volume, params);
  }
  if (name.ends_with(".nrrd") || name.ends_with(".nhdr")) return read_nrrd(path, params);
  if (name.ends_with(".nii") || name.ends_with(".nii.gz")) return read_nifti(path, params);
  if (name.ends_with(".vti")) return read_vti(path, params);
  if (name.ends_with(".pvti")) return read_pvti(path, params);
  if (name.ends_with(".vtk")) return read_vtk_legacy(path, params);
  if (is_dicom_path(path)) {
    DicomParams dicom;
    dicom.series = params.dicom_series;
    return read_dicom(path, dicom);
  }
  throw_bad_input(path, "unknown volume format (expected .nrrd, .nhdr, .nii, .nii.gz, .vti, .pvti, .vtk, .zarr, .h5, "
                        "DICOM, or raw parameters)");
}

}  // namespace lamina
