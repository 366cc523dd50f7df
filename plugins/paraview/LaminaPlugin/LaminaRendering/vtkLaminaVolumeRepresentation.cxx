#include "vtkLaminaVolumeRepresentation.h"

#include "vtkLaminaVolumeMapper.h"
#include "vtkObjectFactory.h"

vtkStandardNewMacro(vtkLaminaVolumeRepresentation);

vtkLaminaVolumeRepresentation::vtkLaminaVolumeRepresentation() {
  this->VolumeMapper = vtkSmartPointer<vtkLaminaVolumeMapper>::New();
}

vtkLaminaVolumeRepresentation::~vtkLaminaVolumeRepresentation() = default;

vtkLaminaVolumeMapper* vtkLaminaVolumeRepresentation::LaminaMapper() {
  return static_cast<vtkLaminaVolumeMapper*>(this->VolumeMapper.GetPointer());
}

void vtkLaminaVolumeRepresentation::SetLaminaSamplesPerVoxel(double value) {
  this->LaminaMapper()->SetSamplesPerVoxel(value);
}
void vtkLaminaVolumeRepresentation::SetLaminaSkipEmptySpace(int value) {
  this->LaminaMapper()->SetSkipEmptySpace(value != 0);
}
void vtkLaminaVolumeRepresentation::SetLaminaPreintegrated(int value) {
  this->LaminaMapper()->SetPreintegrated(value != 0);
}
void vtkLaminaVolumeRepresentation::SetLaminaTextureBudgetMB(int value) {
  this->LaminaMapper()->SetTextureBudgetMB(value);
}

void vtkLaminaVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
}
