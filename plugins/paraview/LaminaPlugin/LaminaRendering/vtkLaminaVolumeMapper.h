// vtkLaminaVolumeMapper: a vtkVolumeMapper that renders vtkImageData with
// lamina's slice3d in the render window's own GL context, its rays ended by
// the opaque geometry already in the depth buffer (host_renderer.h).
//
// What it reads each frame: the input's scalars (the array and component
// the mapper and the colour function select), the image's spacing, origin
// and direction and the volume's matrix, the volume property's colour and
// opacity functions (nodes, midpoints, sharpness, colour space), scalar
// opacity unit distance, shading and its coefficients, and the active
// camera. What it cannot render (non-image input, a cell array, a scalar
// type lamina does not hold, a GL context without 3.3 core) it names once
// on VTK's error output and hands to vtkMultiBlockVolumeMapper, the mapper
// of ParaView's own Volume representation (image data, rectilinear grids,
// partitioned data sets).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "LaminaRenderingModule.h"
#include "vtkVolumeMapper.h"

class vtkMultiBlockVolumeMapper;

class LAMINARENDERING_EXPORT vtkLaminaVolumeMapper : public vtkVolumeMapper {
 public:
  static vtkLaminaVolumeMapper* New();
  vtkTypeMacro(vtkLaminaVolumeMapper, vtkVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Samples per voxel along the view (lamina's --sample-distance as a
  // fraction of the smallest spacing); 0: lamina's default (2).
  vtkSetClampMacro(SamplesPerVoxel, double, 0.0, 64.0);
  vtkGetMacro(SamplesPerVoxel, double);
  // Empty-space skipping and early ray termination (lamina's --no-skip turns both off).
  vtkSetMacro(SkipEmptySpace, bool);
  vtkGetMacro(SkipEmptySpace, bool);
  // Pre-integrated classification (lamina's --preintegrated).
  vtkSetMacro(Preintegrated, bool);
  vtkGetMacro(Preintegrated, bool);
  // Texture memory slice3d may hold, in MB (0: what the GL offers); a
  // volume beyond it is paged.
  vtkSetClampMacro(TextureBudgetMB, int, 0, 1 << 30);
  vtkGetMacro(TextureBudgetMB, int);
  // Distributed rendering (vtkLaminaVolumeRepresentation sets these on each
  // rank): the input is a piece of an image whose points span whole_extent,
  // its own points (without ghosts) owned_extent. lamina then renders only
  // the part of the whole's box that the piece owns: between neighbouring
  // pieces the plane of their shared samples, at the whole's faces the
  // whole's box, with the whole's camera, slice lattice and classification,
  // so the parts composite to the single-process image.
  void SetPiece(const int whole_extent[6], const int owned_extent[6]);
  void ClearPiece();
  // The whole image's range of a point array's component (-1: the
  // magnitude), the same on every rank; a part's transfer table spans it.
  void SetWholeRange(const char* array, int component, double lo, double hi);
  void ClearWholeRanges();
  // Whether the last Render fell back to ParaView's own mapper, and why.
  bool GetUsedFallback() const { return this->UsedFallback; }
  const char* GetFallbackReason() const { return this->FallbackReason.c_str(); }

  void Render(vtkRenderer* renderer, vtkVolume* volume) override;
  void ReleaseGraphicsResources(vtkWindow* window) override;

 protected:
  vtkLaminaVolumeMapper();
  ~vtkLaminaVolumeMapper() override;
  // Any data set or tree of them: what lamina cannot render reaches Render,
  // which names it and hands it to the fallback.
  int FillInputPortInformation(int port, vtkInformation* info) override;

 private:
  vtkLaminaVolumeMapper(const vtkLaminaVolumeMapper&) = delete;
  void operator=(const vtkLaminaVolumeMapper&) = delete;

  void RenderFallback(vtkRenderer* renderer, vtkVolume* volume, const std::string& reason);

  double SamplesPerVoxel = 0.0;
  bool SkipEmptySpace = true;
  bool Preintegrated = false;
  int TextureBudgetMB = 0;
  bool HasPiece = false;
  int WholeExtent[6] = {0, -1, 0, -1, 0, -1};
  int OwnedExtent[6] = {0, -1, 0, -1, 0, -1};
  std::map<std::string, std::pair<double, double>> WholeRanges;  // "name/component"
  bool UsedFallback = false;
  std::string FallbackReason;

  struct Internals;
  std::unique_ptr<Internals> Internal;
  vtkMultiBlockVolumeMapper* Fallback = nullptr;
};
