#include "vtkLaminaVolumeRepresentation.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "vtkCharArray.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkLaminaVolumeMapper.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

vtkStandardNewMacro(vtkLaminaVolumeRepresentation);

vtkLaminaVolumeRepresentation::vtkLaminaVolumeRepresentation() {
  this->VolumeMapper = vtkSmartPointer<vtkLaminaVolumeMapper>::New();
}

vtkLaminaVolumeRepresentation::~vtkLaminaVolumeRepresentation() = default;

vtkLaminaVolumeMapper* vtkLaminaVolumeRepresentation::LaminaMapper() {
  return static_cast<vtkLaminaVolumeMapper*>(this->VolumeMapper.GetPointer());
}

int vtkLaminaVolumeRepresentation::RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
                                                       vtkInformationVector* outputVector) {
  if (!this->Superclass::RequestUpdateExtent(request, inputVector, outputVector)) return 0;
  for (int i = 0; i < inputVector[0]->GetNumberOfInformationObjects(); ++i) {
    vtkInformation* info = inputVector[0]->GetInformationObject(i);
    if (info->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()) > 1)
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), kGhostLevels);
  }
  return 1;
}

int vtkLaminaVolumeRepresentation::RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                                               vtkInformationVector* outputVector) {
  // The superclass keeps the piece without its ghost cells (this->Cache),
  // whose bounds order the ranks' images.
  if (!this->Superclass::RequestData(request, inputVector, outputVector)) return 0;
  vtkLaminaVolumeMapper* mapper = this->LaminaMapper();
  mapper->ClearPiece();
  vtkImageData* input = inputVector[0]->GetNumberOfInformationObjects() == 1 ? vtkImageData::GetData(inputVector[0], 0)
                                                                             : nullptr;
  auto* owned = vtkImageData::SafeDownCast(this->Cache);
  this->GatherWholeRanges(input && owned ? input : nullptr);
  if (!input || !owned) return 1;
  int whole[6], extent[6], own[6];
  std::copy(this->WholeExtent, this->WholeExtent + 6, whole);
  input->GetExtent(extent);
  owned->GetExtent(own);
  if (std::equal(own, own + 6, whole)) return 1;
  // A part: lamina samples the piece with its ghosts, draws only its own extent.
  if (!std::equal(extent, extent + 6, own)) {
    vtkNew<vtkImageData> ghosted;
    ghosted->ShallowCopy(input);
    this->Cache = ghosted.GetPointer();
    this->VolumeMapper->SetInputData(ghosted);
  }
  mapper->SetPiece(whole, own);
  return 1;
}

// Every point array's range per component (and of the magnitude, -1) over
// all ranks' pieces: each rank sends "name\tcomponent\tlo\thi\n" lines.
// Called on every rank (an empty piece sends nothing), as RequestData is.
void vtkLaminaVolumeRepresentation::GatherWholeRanges(vtkImageData* piece) {
  vtkLaminaVolumeMapper* mapper = this->LaminaMapper();
  mapper->ClearWholeRanges();
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  if (!controller || controller->GetNumberOfProcesses() < 2) return;
  std::ostringstream mine;
  mine.precision(17);
  vtkPointData* points = piece ? piece->GetPointData() : nullptr;
  for (int a = 0; points && a < points->GetNumberOfArrays(); ++a) {
    vtkDataArray* array = points->GetArray(a);
    if (!array || !array->GetName() || array->GetNumberOfTuples() == 0) continue;
    const int components = array->GetNumberOfComponents();
    for (int c = components > 1 ? -1 : 0; c < components; ++c) {
      double range[2];
      array->GetRange(range, c);
      mine << array->GetName() << '\t' << c << '\t' << range[0] << '\t' << range[1] << '\n';
    }
  }
  const std::string text = mine.str();
  vtkNew<vtkCharArray> sent, received;
  sent->SetNumberOfTuples(vtkIdType(text.size()));
  std::copy(text.begin(), text.end(), sent->GetPointer(0));
  controller->AllGatherV(sent, received);
  std::map<std::pair<std::string, int>, std::pair<double, double>> ranges;
  std::istringstream all(std::string(received->GetPointer(0), size_t(received->GetNumberOfTuples())));
  std::string name, line;
  while (std::getline(all, line)) {
    std::istringstream fields(line);
    int component = 0;
    double lo = 0, hi = 0;
    if (!std::getline(fields, name, '\t') || !(fields >> component >> lo >> hi)) continue;
    auto [at, added] = ranges.try_emplace({name, component}, lo, hi);
    if (!added) at->second = {std::min(at->second.first, lo), std::max(at->second.second, hi)};
  }
  for (const auto& [key, range] : ranges)
    mapper->SetWholeRange(key.first.c_str(), key.second, range.first, range.second);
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
