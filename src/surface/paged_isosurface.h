// Isosurfaces of volumes that are not held in memory whole, and the host
// memory an extraction takes.
//
//   isosurface_budget budget;
//   budget.memory_mb = 2048;  // --memory
//   surface_mesh mesh = extract_isosurface_paged(volume, params, budget);
//
// A memory-mapped volume is read where it lies, and the pages the passes have
// read are released as they move on (volume/mapped_file.h's window). A volume
// left in its chunks (Volume::chunks: OME-Zarr, HDF5) or read by layers (a
// .pvti's pieces) is decoded a stage of z layers at a time into a window that
// reserves the volume's addresses but holds only the stage's layers, so the
// extraction reads the same samples at the same places and the mesh is the
// same, byte for byte, as the mesh of the volume in memory.
//
// With a budget, the mesh (vertices, normals, triangles), the extraction's
// counts and side bytes, the samples held, the topology checks' edges and a
// reserve for the program must fit: once the passes have counted the mesh,
// and before its arrays are allocated, a mesh that does not fit is a
// bad-input error naming the volume and the megabytes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "lamina/surface/isosurface.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct isosurface_budget {
  int64_t memory_mb = 0;         // --memory MB; 0: none (nothing is checked)
  bool topology_checks = false;  // measure_topology runs on the mesh afterwards (its edges count)
  bool smoothing = false;        // smooth_mesh runs on the mesh afterwards (surface/smoothing.h)
};

// Host memory of the program besides the volume, the extraction and the mesh.
inline constexpr uint64_t kMeshReserveBytes = uint64_t(96) << 20;

// Bytes of a mesh's arrays: positions and normals (12 bytes each) a vertex, 12 a triangle.
uint64_t mesh_bytes(uint64_t vertices, uint64_t triangles);
// Bytes measure_topology holds for a mesh: its directed edges, union-find and marks.
uint64_t topology_check_bytes(uint64_t vertices, uint64_t triangles);
// Bytes the extraction's passes hold besides the samples and the mesh: the
// per-row counts and prefix sums of every isovalue, each thread's side bytes,
// and with face normals their sums.
uint64_t extraction_working_bytes(const Volume& volume, const isosurface_params& params, uint64_t vertices);
// Bytes of samples extract_isosurface_paged holds resident for `volume`:
// all of them in memory; a mapping's release window and a stage; a chunked
// volume's chunk cache, its window and a stage's decoded copy.
uint64_t resident_sample_bytes(const Volume& volume, const isosurface_budget& budget);

// z layers [first, end) of the whole volume's samples, as stored (x fastest),
// written to `out` (dims.x * dims.y * (end - first) samples).
using layer_reader = std::function<void(int64_t first, int64_t end, uint8_t* out)>;

// The isosurface of `volume`, wherever its samples are (see above). Throws a
// bad-input error naming volume.source when the budget does not hold it.
surface_mesh extract_isosurface_paged(const Volume& volume, const isosurface_params& params,
                                      const isosurface_budget& budget = {});

// A volume read a stage of z layers at a time: a .pvti left in its piece
// files. `geometry` has no voxels; its stored_range is found in one pass.
struct layered_volume {
  Volume geometry;
  layer_reader read;
  int64_t stage_layers = 0;  // the thinnest piece: each piece is read about once per stage it overlaps
};
// Opens the .pvti `path` from its layout and its first layer (the stored range not yet known).
layered_volume open_pvti_layers(const std::string& path, const ReadParams& params = {});
// Sets the geometry's stored_range, reading a stage of layers at a time.
void find_stored_range(layered_volume& layered);

// The isosurface of the volume `geometry` describes (its dims, type, rescale,
// placement and stored_range; no voxels) whose samples `read` gives, a stage
// of `stage_layers` cell layers at a time.
surface_mesh extract_isosurface_by_layers(const Volume& geometry, const layer_reader& read, int64_t stage_layers,
                                          const isosurface_params& params, const isosurface_budget& budget = {});

}  // namespace lamina
