#include "vtkLaminaVolumeMapper.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <vector>

#include "host_renderer.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLState.h"
#include "vtkPiecewiseFunction.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkMultiBlockVolumeMapper.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

vtkStandardNewMacro(vtkLaminaVolumeMapper);

namespace {

// A reason to fall back, carried to Render's one message.
struct Unsupported {
  std::string reason;
};

// lamina's voxel type for a VTK scalar type; double (and 64-bit integers)
// are held as f32.
bool voxel_type(int vtk_type, lamina::VoxelType& type) {
  switch (vtk_type) {
    case VTK_UNSIGNED_CHAR: type = lamina::VoxelType::u8; return true;
    case VTK_CHAR:
    case VTK_SIGNED_CHAR: type = lamina::VoxelType::i8; return true;
    case VTK_UNSIGNED_SHORT: type = lamina::VoxelType::u16; return true;
    case VTK_SHORT: type = lamina::VoxelType::i16; return true;
    case VTK_UNSIGNED_INT: type = lamina::VoxelType::u32; return true;
    case VTK_INT: type = lamina::VoxelType::i32; return true;
    case VTK_FLOAT: type = lamina::VoxelType::f32; return true;
    default: return false;
  }
}

glm::dvec3 vec3(const double* v) { return glm::dvec3(v[0], v[1], v[2]); }

// VTK's matrices are row-major; glm's are column-major.
glm::dmat4 to_glm(vtkMatrix4x4* m) {
  glm::dmat4 g(1.0);
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) g[col][row] = m->GetElement(row, col);
  return g;
}

// The geometry in world space of the image's points over `extent` (the
// image's own, or the whole of which it is a piece): its first sample,
// direction, spacing under the prop's matrix, as lamina holds it (origin at
// the box corner, half a sample before sample 0; orthonormal direction).
void set_geometry(lamina::Volume& volume, vtkImageData* image, const int extent[6], vtkVolume* prop) {
  volume.dims = glm::ivec3(extent[1] - extent[0] + 1, extent[3] - extent[2] + 1, extent[5] - extent[4] + 1);
  glm::dmat3 direction(1.0);
  vtkMatrix3x3* d = image->GetDirectionMatrix();
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) direction[col][row] = d->GetElement(row, col);
  const glm::dvec3 spacing = vec3(image->GetSpacing());
  double first[3];
  image->TransformIndexToPhysicalPoint(extent[0], extent[2], extent[4], first);
  const glm::dvec3 first_sample = vec3(first);
  const glm::dmat4 matrix = to_glm(prop->GetMatrix());
  const glm::dmat3 linear = glm::dmat3(matrix) * direction;
  glm::dvec3 scale;
  for (int axis = 0; axis < 3; ++axis) scale[axis] = glm::length(linear[axis]);
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      if (std::abs(glm::dot(linear[a], linear[b])) > 1e-9 * scale[a] * scale[b])
        throw Unsupported{"the volume's transform shears its axes"};
  for (int axis = 0; axis < 3; ++axis) volume.direction[axis] = linear[axis] / scale[axis];
  volume.spacing = spacing * scale;
  const glm::dvec3 corner = first_sample - direction * (0.5 * spacing);
  volume.origin = glm::dvec3(matrix * glm::dvec4(corner, 1.0));
}

// The samples: VTK's array itself where it is one component of a type
// lamina holds (no copy); else the chosen component, or the magnitude, as f32.
void set_samples(lamina::Volume& volume, vtkDataArray* scalars, int component, bool magnitude) {
  const vtkIdType n = scalars->GetNumberOfTuples();
  if (n != vtkIdType(volume.voxel_count()))
    throw Unsupported{"the array has " + std::to_string(n) + " values for " + std::to_string(volume.voxel_count()) +
                      " points"};
  const int components = scalars->GetNumberOfComponents();
  lamina::VoxelType type;
  if (components == 1 && voxel_type(scalars->GetDataType(), type)) {
    volume.type = type;
    double range[2];
    scalars->GetRange(range, 0);
    volume.stored_range = {range[0], range[1]};
    auto owner = std::make_shared<vtkSmartPointer<vtkDataArray>>(scalars);
    volume.voxels = lamina::VoxelBuffer::view(static_cast<const uint8_t*>(scalars->GetVoidPointer(0)),
                                              size_t(n) * size_t(scalars->GetDataTypeSize()), owner);
    return;
  }
  std::vector<uint8_t> bytes(size_t(n) * sizeof(float));
  auto* values = reinterpret_cast<float*>(bytes.data());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (vtkIdType i = 0; i < n; ++i) {
    double v = 0;
    if (magnitude) {
      for (int c = 0; c < components; ++c) v += scalars->GetComponent(i, c) * scalars->GetComponent(i, c);
      v = std::sqrt(v);
    } else {
      v = scalars->GetComponent(i, component);
    }
    values[i] = float(v);
    lo = std::min(lo, double(values[i]));
    hi = std::max(hi, double(values[i]));
  }
  volume.type = lamina::VoxelType::f32;
  volume.stored_range = {lo, hi};
  volume.voxels = lamina::VoxelBuffer(std::move(bytes));
  volume.notes.push_back(magnitude ? "the magnitude, as f32" : "component " + std::to_string(component) + ", as f32");
}

// The box of the volume's frame whose sample points a piece owns: its own
// extent, out to the whole's box where it reaches the whole's faces, else
// up to the planes of the samples it shares with its neighbours.
lamina::Box owned_box(const lamina::Volume& whole, const int whole_extent[6], const int owned_extent[6]) {
  lamina::Box box{glm::dvec3(0.0), glm::dvec3(whole.dims) * whole.spacing};
  for (int a = 0; a < 3; ++a) {
    if (owned_extent[2 * a] > whole_extent[2 * a])
      box.min[a] = (owned_extent[2 * a] - whole_extent[2 * a] + 0.5) * whole.spacing[a];
    if (owned_extent[2 * a + 1] < whole_extent[2 * a + 1])
      box.max[a] = (owned_extent[2 * a + 1] - whole_extent[2 * a] + 0.5) * whole.spacing[a];
  }
  return box;
}

std::string range_key(const std::string& array, int component) { return array + "/" + std::to_string(component); }

lamina::ColorSpace color_space(int vtk_space) {
  switch (vtk_space) {
    case VTK_CTF_HSV: return lamina::ColorSpace::hsv;
    case VTK_CTF_LAB: return lamina::ColorSpace::lab;
    case VTK_CTF_DIVERGING: return lamina::ColorSpace::diverging;
    case VTK_CTF_LAB_CIEDE2000: return lamina::ColorSpace::ciede2000;
    case VTK_CTF_STEP: return lamina::ColorSpace::step;
    default: return lamina::ColorSpace::rgb;
  }
}

// The volume property's functions, node for node (lamina evaluates them as VTK does).
lamina::TransferFunction transfer_function(vtkVolumeProperty* property) {
  lamina::TransferFunction tf;
  tf.name = "ParaView";
  vtkColorTransferFunction* ctf = property->GetRGBTransferFunction(0);
  for (int i = 0; i < ctf->GetSize(); ++i) {
    double node[6];
    ctf->GetNodeValue(i, node);
    tf.colors.push_back({node[0], glm::dvec3(node[1], node[2], node[3]), node[4], node[5]});
  }
  tf.color_space = color_space(ctf->GetColorSpace());
  tf.hsv_wrap = ctf->GetHSVWrap() != 0;
  tf.nan_color = vec3(ctf->GetNanColor());
  vtkPiecewiseFunction* pwf = property->GetScalarOpacity(0);
  for (int i = 0; i < pwf->GetSize(); ++i) {
    double node[4];
    pwf->GetNodeValue(i, node);
    tf.opacities.push_back({node[0], node[1], node[2], node[3]});
  }
  if (tf.colors.empty() || tf.opacities.empty()) throw Unsupported{"the colour or opacity function has no points"};
  tf.opacity_unit_distance = property->GetScalarOpacityUnitDistance(0);
  return tf;
}

// vtkCamera to lamina's Camera of the renderer's viewport.
lamina::Camera camera(vtkCamera* cam, int width, int height) {
  lamina::Camera c;
  c.eye = vec3(cam->GetPosition());
  c.center = vec3(cam->GetFocalPoint());
  c.forward = glm::normalize(c.center - c.eye);
  const glm::dvec3 up = vec3(cam->GetViewUp());
  c.up = glm::normalize(up - glm::dot(up, c.forward) * c.forward);
  c.right = glm::cross(c.forward, c.up);
  c.perspective = !cam->GetParallelProjection();
  if (c.perspective && cam->GetUseHorizontalViewAngle()) throw Unsupported{"a horizontal view angle"};
  c.half_height = c.perspective ? std::tan(cam->GetViewAngle() * M_PI / 360.0) : cam->GetParallelScale();
  c.width = width;
  c.height = height;
  return c;
}

// The shift in whole pixels of the view `view_projection` (the projection
// the host renders with) from the camera `c`, whose focal point is at the
// view's centre and whose half height spans half the view: IceT's floating
// viewport (parallel ParaView) draws a rank's screen region in the corner of
// its buffer by such a shift. A projection that is not the camera's up to a
// whole-pixel shift (a tile of a larger image, a window centre between
// pixels) is not lamina's camera.
glm::ivec2 pixel_shift(const glm::dmat4& view_projection, const lamina::Camera& c) {
  const auto ndc = [&](const glm::dvec3& p) {
    const glm::dvec4 clip = view_projection * glm::dvec4(p, 1.0);
    return glm::dvec2(clip) / clip.w;
  };
  const double reach = c.perspective ? c.half_height * glm::length(c.center - c.eye) : c.half_height;
  const glm::dvec2 centre = ndc(c.center);
  const glm::dvec2 top = ndc(c.center + reach * c.up) - centre;
  const glm::dvec2 side = ndc(c.center + reach * c.aspect() * c.right) - centre;
  const glm::dvec2 pixels = centre * glm::dvec2(c.width, c.height) * 0.5;
  const glm::dvec2 whole = glm::round(pixels);
  if (std::abs(top.y - 1) > 1e-6 || std::abs(side.x - 1) > 1e-6 || std::abs(top.x) > 1e-6 || std::abs(side.y) > 1e-6 ||
      glm::any(glm::greaterThan(glm::abs(pixels - whole), glm::dvec2(1e-3))))
    throw Unsupported{"the view's projection is not its camera's (a tile, or a window centre between pixels)"};
  return glm::ivec2(whole);
}

}  // namespace

struct vtkLaminaVolumeMapper::Internals {
  std::unique_ptr<lamina::HostVolumeRenderer> renderer;
  vtkRenderWindow* window = nullptr;  // whose context `renderer` draws in
  std::shared_ptr<const lamina::Volume> volume;
  vtkDataArray* array = nullptr;       // what `volume` was made from
  vtkMTimeType made_at = 0;
  int component = -2;                  // -1: magnitude
  glm::dmat4 matrix{1.0};              // the prop's, when `volume` was made
  std::optional<lamina::Box> owned;    // a piece's box (SetPiece), when `volume` was made
  std::array<int, 12> piece{};         // the extents `owned` was made for
  vtkSmartPointer<vtkImageData> fallback_input;  // a piece without its ghosts, for the fallback
  std::string reported;                // the last fallback reason printed
};

vtkLaminaVolumeMapper::vtkLaminaVolumeMapper() : Internal(std::make_unique<Internals>()) {}

vtkLaminaVolumeMapper::~vtkLaminaVolumeMapper() {
  if (this->Fallback) this->Fallback->Delete();
}

void vtkLaminaVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol) {
  Internals& I = *this->Internal;
  try {
    vtkDataObject* input = this->GetInputDataObject(0, 0);
    auto* image = vtkImageData::SafeDownCast(input);
    if (!image)
      throw Unsupported{std::string("the input is ") + (input ? input->GetClassName() : "missing") + ", not image data"};
    int cell_flag = 0;
    vtkDataArray* scalars = vtkAbstractMapper::GetScalars(image, this->ScalarMode, this->ArrayAccessMode,
                                                          this->ArrayId, this->ArrayName, cell_flag);
    if (!scalars) throw Unsupported{"the image has no such scalar array"};
    const std::string name = scalars->GetName() ? scalars->GetName() : "(unnamed)";
    if (cell_flag) throw Unsupported{"'" + name + "' is a cell array; lamina samples point data"};
    if (this->Cropping) throw Unsupported{"cropping"};
    if (this->BlendMode != COMPOSITE_BLEND && this->BlendMode != MAXIMUM_INTENSITY_BLEND)
      throw Unsupported{"blend mode " + std::to_string(this->BlendMode)};
    vtkVolumeProperty* property = vol->GetProperty();
    if (scalars->GetNumberOfComponents() > 1 && !property->GetIndependentComponents())
      throw Unsupported{"'" + name + "' has dependent components (colours), which lamina does not map"};
    vtkColorTransferFunction* ctf = property->GetRGBTransferFunction(0);
    const int component = scalars->GetNumberOfComponents() == 1                ? 0
                          : ctf->GetVectorMode() == vtkScalarsToColors::MAGNITUDE ? -1
                                                                                 : ctf->GetVectorComponent();

    // The renderer lives in this window's context, made again for another window.
    vtkRenderWindow* window = ren->GetRenderWindow();
    if (!vtkOpenGLRenderWindow::SafeDownCast(window)) throw Unsupported{"the render window is not an OpenGL one"};
    if (!I.renderer || I.window != window) {
      I.renderer.reset();
      I.volume.reset();
      // Adopting the context probes it (framebuffers, textures): VTK's
      // cached state is saved before and put back after.
      vtkOpenGLState* state = static_cast<vtkOpenGLRenderWindow*>(window)->GetState();
      state->Push();
      state->PushFramebufferBindings();
      try {
        I.renderer = std::make_unique<lamina::HostVolumeRenderer>();
      } catch (...) {
        state->Reset();
        state->ResetFramebufferBindings();
        state->PopFramebufferBindings();
        state->Pop();
        throw;
      }
      state->Reset();
      state->ResetFramebufferBindings();
      state->PopFramebufferBindings();
      state->Pop();
      I.window = window;
    }

    // The volume is made again for new data or a moved prop, not for a new
    // transfer function (vtkVolume's own time counts its property's changes).
    const vtkMTimeType changed = std::max(image->GetMTime(), scalars->GetMTime());
    const glm::dmat4 matrix = to_glm(vol->GetMatrix());
    std::array<int, 12> piece{};
    std::copy(this->WholeExtent, this->WholeExtent + 6, piece.begin());
    std::copy(this->OwnedExtent, this->OwnedExtent + 6, piece.begin() + 6);
    if (!I.volume || I.array != scalars || I.component != component || I.made_at < changed || I.matrix != matrix ||
        (this->HasPiece ? !I.owned || I.piece != piece : bool(I.owned))) {
      int extent[6];
      image->GetExtent(extent);
      auto volume = std::make_shared<lamina::Volume>();
      set_geometry(*volume, image, extent, vol);
      set_samples(*volume, scalars, std::max(component, 0), component < 0);
      volume->source = "ParaView's image";
      volume->array = name;
      I.owned.reset();
      if (this->HasPiece) {
        // A part: the whole's geometry and value range, this piece's samples.
        lamina::Volume whole;
        set_geometry(whole, image, this->WholeExtent, vol);
        whole.type = volume->type;
        whole.source = volume->source;
        whole.array = name;
        const auto range = this->WholeRanges.find(range_key(name, component));
        if (range == this->WholeRanges.end())
          throw Unsupported{"the whole image's range of '" + name + "' is not known on this rank"};
        whole.stored_range = {range->second.first, range->second.second};
        const glm::ivec3 first(extent[0] - this->WholeExtent[0], extent[2] - this->WholeExtent[2],
                               extent[4] - this->WholeExtent[4]);
        I.renderer->share_volume_part(whole, volume, first);
        I.owned = owned_box(whole, this->WholeExtent, this->OwnedExtent);
      } else {
        I.renderer->share_volume(volume);
      }
      I.volume = volume;
      I.array = scalars;
      I.component = component;
      I.made_at = changed;
      I.matrix = matrix;
      I.piece = piece;
    }
    I.renderer->set_transfer_function(transfer_function(property));

    int width = 0, height = 0, x0 = 0, y0 = 0;
    ren->GetTiledSizeAndOrigin(&width, &height, &x0, &y0);
    lamina::HostFrameParams frame;
    vtkCamera* cam = ren->GetActiveCamera();
    frame.camera = camera(cam, width, height);
    vtkMatrix4x4* view_projection = cam->GetCompositeProjectionTransformMatrix(double(width) / height, -1, 1);
    frame.clip_to_world = glm::inverse(to_glm(view_projection));
    frame.pixel_shift = pixel_shift(to_glm(view_projection), frame.camera);
    lamina::RenderParams& params = frame.render;
    params.mip = this->BlendMode == MAXIMUM_INTENSITY_BLEND;
    params.shading = property->GetShade(0) != 0 && !params.mip;
    params.shading_params = {property->GetAmbient(0), property->GetDiffuse(0), property->GetSpecular(0),
                             property->GetSpecularPower(0)};
    if (this->SamplesPerVoxel > 0) {
      const lamina::Volume& v = *I.volume;
      params.sample_distance = std::min({v.spacing.x, v.spacing.y, v.spacing.z}) / this->SamplesPerVoxel;
    }
    params.skip_empty_space = this->SkipEmptySpace;
    params.early_termination = this->SkipEmptySpace;
    params.preintegrated = this->Preintegrated;
    params.texture_budget_mb = this->TextureBudgetMB;
    params.owned_box = I.owned;
    I.renderer->draw(frame);
    this->UsedFallback = false;
    this->FallbackReason.clear();
  } catch (const Unsupported& e) {
    this->RenderFallback(ren, vol, e.reason);
  } catch (const std::exception& e) {
    I.renderer.reset();
    I.volume.reset();
    this->RenderFallback(ren, vol, e.what());
  }
}

void vtkLaminaVolumeMapper::RenderFallback(vtkRenderer* ren, vtkVolume* vol, const std::string& reason) {
  Internals& I = *this->Internal;
  if (reason != I.reported) {
    vtkWarningMacro(<< "lamina cannot render this volume: " << reason
                    << "; ParaView's own volume mapper (vtkMultiBlockVolumeMapper) renders it instead.");
    I.reported = reason;
  }
  this->UsedFallback = true;
  this->FallbackReason = reason;
  if (!this->GetInputAlgorithm() || !this->GetInputDataObject(0, 0)) return;
  if (!this->Fallback) this->Fallback = vtkMultiBlockVolumeMapper::New();
  auto* image = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
  int extent[6] = {0, -1, 0, -1, 0, -1};
  if (image) image->GetExtent(extent);
  if (image && this->HasPiece && !std::equal(extent, extent + 6, this->OwnedExtent)) {
    // ParaView's mapper takes the piece without its ghost layers, which the
    // neighbouring ranks draw.
    if (!I.fallback_input || I.fallback_input->GetMTime() < image->GetMTime()) {
      I.fallback_input = vtkSmartPointer<vtkImageData>::New();
      I.fallback_input->ShallowCopy(image);
      I.fallback_input->Crop(this->OwnedExtent);
    }
    this->Fallback->SetInputData(I.fallback_input);
  } else {
    this->Fallback->SetInputConnection(this->GetInputConnection(0, 0));
  }
  this->Fallback->SetScalarMode(this->ScalarMode);
  this->Fallback->SetArrayAccessMode(this->ArrayAccessMode);
  if (this->ArrayAccessMode == VTK_GET_ARRAY_BY_ID)
    this->Fallback->SelectScalarArray(this->ArrayId);
  else
    this->Fallback->SelectScalarArray(this->ArrayName);
  this->Fallback->SetBlendMode(this->BlendMode);
  this->Fallback->SetCropping(this->Cropping);
  this->Fallback->SetCroppingRegionPlanes(this->CroppingRegionPlanes);
  vtkColorTransferFunction* ctf = vol->GetProperty()->GetRGBTransferFunction(0);
  this->Fallback->SetVectorMode(ctf->GetVectorMode());
  this->Fallback->SetVectorComponent(ctf->GetVectorComponent());
  this->Fallback->Render(ren, vol);
}

int vtkLaminaVolumeMapper::FillInputPortInformation(int, vtkInformation* info) {
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataObjectTree");
  return 1;
}

void vtkLaminaVolumeMapper::SetPiece(const int whole_extent[6], const int owned_extent[6]) {
  if (this->HasPiece && std::equal(whole_extent, whole_extent + 6, this->WholeExtent) &&
      std::equal(owned_extent, owned_extent + 6, this->OwnedExtent))
    return;
  this->HasPiece = true;
  std::copy(whole_extent, whole_extent + 6, this->WholeExtent);
  std::copy(owned_extent, owned_extent + 6, this->OwnedExtent);
  this->Modified();
}

void vtkLaminaVolumeMapper::ClearPiece() {
  if (!this->HasPiece) return;
  this->HasPiece = false;
  this->Modified();
}

void vtkLaminaVolumeMapper::SetWholeRange(const char* array, int component, double lo, double hi) {
  this->WholeRanges[range_key(array ? array : "", component)] = {lo, hi};
}

void vtkLaminaVolumeMapper::ClearWholeRanges() { this->WholeRanges.clear(); }

void vtkLaminaVolumeMapper::ReleaseGraphicsResources(vtkWindow* window) {
  Internals& I = *this->Internal;
  if (I.renderer && window == I.window) {
    window->MakeCurrent();
    I.renderer.reset();
    I.volume.reset();
    I.window = nullptr;
  }
  if (this->Fallback) this->Fallback->ReleaseGraphicsResources(window);
  this->Superclass::ReleaseGraphicsResources(window);
}

void vtkLaminaVolumeMapper::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SamplesPerVoxel: " << this->SamplesPerVoxel << "\n"
     << indent << "SkipEmptySpace: " << this->SkipEmptySpace << "\n"
     << indent << "Preintegrated: " << this->Preintegrated << "\n"
     << indent << "TextureBudgetMB: " << this->TextureBudgetMB << "\n"
     << indent << "UsedFallback: " << this->UsedFallback << "\n";
}
