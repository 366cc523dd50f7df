// vtkLaminaVolumeRepresentation: ParaView's image-data volume
// representation with vtkLaminaVolumeMapper as its mapper: the "lamina"
// entry of the representation menu (LaminaRepresentation.xml). Everything
// the "Volume" representation takes (colour and opacity functions, unit
// distance, shading, the array) it takes too; lamina's own options are its
// advanced properties.
#pragma once

#include "LaminaRenderingModule.h"
#include "vtkImageVolumeRepresentation.h"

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

 protected:
  vtkLaminaVolumeRepresentation();
  ~vtkLaminaVolumeRepresentation() override;

 private:
  vtkLaminaVolumeRepresentation(const vtkLaminaVolumeRepresentation&) = delete;
  void operator=(const vtkLaminaVolumeRepresentation&) = delete;
  vtkLaminaVolumeMapper* LaminaMapper();
};
