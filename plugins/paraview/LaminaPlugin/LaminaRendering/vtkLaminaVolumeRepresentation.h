// vtkLaminaVolumeRepresentation: ParaView's image-data volume
// representation with vtkLaminaVolumeMapper as its mapper: the "lamina"
// entry of the representation menu (LaminaRepresentation.xml). Everything
// the "Volume" representation takes (colour and opacity functions, unit
// distance, shading, the array) it takes too; lamina's own options are its
// advanced properties.
//
// Distributed (mpiexec pvbatch, pvserver): each rank's piece is rendered as
// a part of the whole image. The representation asks the pipeline for
// kGhostLevels layers of ghost cells around its piece (the samples a part's
// gradients and pre-integrated slabs reach across its faces), gives the
// mapper the piece with them, the piece's own extent (without ghosts) and
// the whole extent, and the whole image's value ranges (gathered from all
// ranks), so every rank classifies as one process does. ParaView orders the
// ranks' images by the pieces' own bounds (vtkImageVolumeRepresentation's
// ordered-compositing bounds), which touch at the shared sample planes
// where the parts meet.
#pragma once

#include "LaminaRenderingModule.h"
#include "vtkImageVolumeRepresentation.h"

class vtkImageData;
class vtkLaminaVolumeMapper;

class LAMINARENDERING_EXPORT vtkLaminaVolumeRepresentation : public vtkImageVolumeRepresentation {
 public:
  static vtkLaminaVolumeRepresentation* New();
  vtkTypeMacro(vtkLaminaVolumeRepresentation, vtkImageVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void SetLaminaSamplesPerVoxel(double value);
  void SetLaminaSkipEmptySpace(int value);
  void SetLaminaPreintegrated(int value);
  void SetLaminaTextureBudgetMB(int value);

  // Ghost layers asked for around a piece when the data is split among ranks.
  static constexpr int kGhostLevels = 2;

 protected:
  vtkLaminaVolumeRepresentation();
  ~vtkLaminaVolumeRepresentation() override;

  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
                          vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                  vtkInformationVector* outputVector) override;

 private:
  vtkLaminaVolumeRepresentation(const vtkLaminaVolumeRepresentation&) = delete;
  void operator=(const vtkLaminaVolumeRepresentation&) = delete;
  vtkLaminaVolumeMapper* LaminaMapper();
  void GatherWholeRanges(vtkImageData* piece);
};
