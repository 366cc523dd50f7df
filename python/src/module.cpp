// lamina._lamina: the C++ library seen from Python (the package lamina wraps it).
//
// Arrays cross without copies where they can: a C-contiguous numpy volume of
// a voxel type becomes a Volume that views the array's memory, and a rendered
// image becomes an array over the Image's own pixels. Rendering releases the
// GIL; lamina::Error turns into lamina.Error (a ValueError) for bad input and
// lamina.GLError (a RuntimeError) for GL failures.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "lamina/common/error.h"
#include "lamina/image/image.h"
#include "lamina/render/render_session.h"
#include "lamina/surface/isosurface.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/array_volume.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/zarr_writer.h"

namespace py = pybind11;

namespace lamina::python {

namespace {

PyObject* g_error = nullptr;     // lamina.Error(ValueError)
PyObject* g_gl_error = nullptr;  // lamina.GLError(RuntimeError)

// ---- volumes ---------------------------------------------------------------

std::string numpy_name(VoxelType type) {
  switch (type) {
    case VoxelType::u8: return "uint8";
    case VoxelType::i8: return "int8";
    case VoxelType::u16: return "uint16";
    case VoxelType::i16: return "int16";
    case VoxelType::u32: return "uint32";
    case VoxelType::i32: return "int32";
    case VoxelType::f32: return "float32";
  }
  return "uint8";
}

// The voxel type a numpy dtype is stored as; float64 and bool are converted
// (to float32, uint8), everything else is refused.
std::optional<VoxelType> voxel_type_of(const py::dtype& dtype, bool* converted) {
  *converted = false;
  const char kind = dtype.kind();
  const size_t size = size_t(dtype.itemsize());
  if (kind == 'u' && size == 1) return VoxelType::u8;
  if (kind == 'i' && size == 1) return VoxelType::i8;
  if (kind == 'u' && size == 2) return VoxelType::u16;
  if (kind == 'i' && size == 2) return VoxelType::i16;
  if (kind == 'u' && size == 4) return VoxelType::u32;
  if (kind == 'i' && size == 4) return VoxelType::i32;
  if (kind == 'f' && size == 4) return VoxelType::f32;
  *converted = true;
  if (kind == 'f' && size == 8) return VoxelType::f32;
  if (kind == 'b') return VoxelType::u8;
  return std::nullopt;
}

glm::dvec3 vec3_arg(const std::vector<double>& v, const char* name, const std::string& source) {
  if (v.size() != 3) throw_bad_input(source, std::string(name) + " needs 3 values (x, y, z), got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

std::shared_ptr<Volume> volume_from_array(const py::array& input, const std::vector<double>& spacing,
                                          const std::vector<double>& origin, const py::object& direction,
                                          double rescale_slope, double rescale_intercept, const std::string& name) {
  if (input.ndim() != 3)
    throw_bad_input(name, "expected a 3D array in (z, y, x) order, got " + std::to_string(input.ndim()) + " dimensions");
  bool converted = false;
  const std::optional<VoxelType> type = voxel_type_of(input.dtype(), &converted);
  if (!type)
    throw_bad_input(name, "dtype " + std::string(py::str(input.dtype())) +
                              " is not supported (uint8, int8, uint16, int16, uint32, int32, float32; "
                              "float64 and bool are converted)");
  ArrayVolumeParams params;
  params.source = name;
  params.spacing = vec3_arg(spacing, "spacing", name);
  params.first_sample = vec3_arg(origin, "origin", name);
  if (!direction.is_none()) {
    const py::array_t<double, py::array::c_style | py::array::forcecast> d(direction);
    if (d.ndim() != 2 || d.shape(0) != 3 || d.shape(1) != 3) throw_bad_input(name, "direction must be a 3x3 matrix");
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) params.direction[col][row] = d.at(row, col);
  }
  params.rescale_slope = rescale_slope;
  params.rescale_intercept = rescale_intercept;
  const glm::ivec3 dims(int(input.shape(2)), int(input.shape(1)), int(input.shape(0)));
  for (int a = 0; a < 3; ++a)
    if (input.shape(a) > (1 << 30)) throw_bad_input(name, "dimension " + std::to_string(input.shape(a)) + " is too large");
  const py::dtype target(numpy_name(*type));
  const bool native = py::bool_(input.dtype().attr("isnative"));
  VoxelBuffer voxels;
  if (!converted && native && (input.flags() & py::array::c_style)) {
    // Viewed as it is: the array outlives every copy of the Volume and is
    // released with the GIL held.
    auto* keep = new py::object(input);
    std::shared_ptr<const void> owner(keep, [](const py::object* o) {
      py::gil_scoped_acquire gil;
      delete o;
    });
    voxels = VoxelBuffer::view(static_cast<const uint8_t*>(input.data()), size_t(input.nbytes()), std::move(owner));
  } else {
    // Copied once, straight into the Volume's storage: numpy converts the
    // type, the byte order and the layout on the way.
    voxels.assign(size_t(input.size()) * voxel_size(*type), 0);
    // (A base object, so that numpy writes into `voxels` instead of a copy of it.)
    py::array destination(target, {input.shape(0), input.shape(1), input.shape(2)}, {}, voxels.data(),
                          py::capsule(voxels.data(), [](void*) {}));
    py::module_::import("numpy").attr("copyto")(destination, input, py::arg("casting") = "unsafe");
  }
  Volume volume = make_array_volume(std::move(voxels), *type, dims, params);
  if (converted) volume.notes.push_back(std::string(py::str(input.dtype())) + " converted to " + numpy_name(*type));
  else if (!volume.voxels.is_view()) volume.notes.push_back("copied: the array is not C-contiguous in native byte order");
  return std::make_shared<Volume>(std::move(volume));
}

std::shared_ptr<Volume> load_volume(const std::string& path, const std::optional<std::vector<int>>& raw_dims,
                                    const std::optional<std::string>& raw_type, const std::vector<double>& raw_spacing,
                                    bool raw_big_endian, const std::string& array, const py::object& component,
                                    const py::object& series, int level, int channel, int time) {
  if (path.rfind("phantom:", 0) == 0) return std::make_shared<Volume>(make_phantom(path.substr(8)));
  std::optional<RawParams> raw;
  if (raw_dims || raw_type) {
    if (!raw_dims || raw_dims->size() != 3) throw_usage("raw_dims", "a raw volume needs raw_dims=(x, y, z)");
    if (!raw_type) throw_usage("raw_type", "a raw volume needs raw_type (u8, i8, u16, i16, u32, i32 or f32)");
    raw = RawParams{};
    raw->dims = {(*raw_dims)[0], (*raw_dims)[1], (*raw_dims)[2]};
    raw->type = parse_voxel_type(*raw_type, "raw_type");
    raw->spacing = vec3_arg(raw_spacing, "raw_spacing", path);
    raw->big_endian = raw_big_endian;
  }
  ReadParams params;
  params.array = array;
  if (!component.is_none()) {
    if (py::isinstance<py::str>(component) && component.cast<std::string>() == "magnitude") {
      params.component = kMagnitude;
    } else if (py::isinstance<py::int_>(component) && component.cast<int>() >= 0) {
      params.component = component.cast<int>();
    } else {
      throw_usage("component", "expected a component number >= 0 or 'magnitude'");
    }
  }
  if (!series.is_none()) params.dicom_series = py::str(series).cast<std::string>();
  if (level < 0) throw_usage("level", "expected a level number >= 0");
  if (channel < -1 || time < -1) throw_usage(channel < -1 ? "channel" : "time", "expected a number >= 0");
  params.level = level;
  params.channel = channel;
  params.time = time;
  py::gil_scoped_release release;
  return std::make_shared<Volume>(read_volume(path, raw, params));
}

// lamina.convert(input, output, ...): lamina convert's conversion (volume/zarr_writer.h).
py::dict convert_volume(const std::string& input, const std::string& output, int chunk, const std::string& compressor,
                        int clevel, int levels, int memory_mb, int level, int channel, int time) {
  ConvertParams params;
  params.chunk = chunk;
  params.compressor = parse_zarr_compressor(compressor, "compressor");
  params.clevel = clevel;
  if (levels < 0) throw_usage("levels", "must be >= 0");
  if (memory_mb < 0) throw_usage("memory_mb", "must be >= 0");
  params.levels = levels;
  params.memory_mb = memory_mb;
  ReadParams read;
  read.level = level;
  read.channel = channel;
  read.time = time;
  ConvertStats stats;
  {
    py::gil_scoped_release release;
    stats = convert_to_ome_zarr(input, std::nullopt, read, output, params);
  }
  py::dict out;
  out["levels"] = stats.levels;
  out["chunks_written"] = stats.chunks_written;
  out["bytes_written"] = stats.bytes_written;
  out["max_slab_bytes"] = stats.max_slab_bytes;
  return out;
}

// The voxels as a read-only (z, y, x) array over the Volume's memory.
py::array voxel_array(const py::object& self) {
  const Volume& v = self.cast<const Volume&>();
  const py::dtype dtype(numpy_name(v.type));
  const auto size = py::ssize_t(voxel_size(v.type));
  py::array a(dtype, {py::ssize_t(v.dims.z), py::ssize_t(v.dims.y), py::ssize_t(v.dims.x)},
              {size * v.dims.x * v.dims.y, size * v.dims.x, size}, v.voxels.data(), self);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// ---- transfer functions ----------------------------------------------------

// Points from Python go through the preset parser, so they are checked with
// the same rules and messages as a ParaView JSON file.
TransferFunction tf_from_points(const std::vector<std::vector<double>>& colors,
                                const std::vector<std::vector<double>>& opacities, const std::string& color_space,
                                const std::optional<double>& unit_distance, const std::string& name) {
  nlohmann::json rgb = nlohmann::json::array(), points = nlohmann::json::array();
  for (const auto& c : colors) {
    if (c.size() != 4) throw_bad_input(name, "a colour point is (x, r, g, b), got " + std::to_string(c.size()) + " values");
    for (double v : c) rgb.push_back(v);
  }
  for (const auto& o : opacities) {
    if (o.size() != 2 && o.size() != 4)
      throw_bad_input(name, "an opacity point is (x, alpha) or (x, alpha, midpoint, sharpness), got " +
                                std::to_string(o.size()) + " values");
    for (double v : o) points.push_back(v);
    if (o.size() == 2) {
      points.push_back(0.5);  // ParaView's default midpoint and sharpness
      points.push_back(0.0);
    }
  }
  nlohmann::json preset = {{"Name", name}, {"ColorSpace", color_space}, {"RGBPoints", rgb}, {"Points", points}};
  if (unit_distance) preset["OpacityUnitDistance"] = *unit_distance;
  return parse_transfer_function(preset.dump(), name);
}

// What render() accepts as tf: a TransferFunction, a preset name / file / "auto", or None.
TransferFunction tf_argument(const py::object& tf, const Volume& volume) {
  if (tf.is_none()) return resolve_transfer_function("", volume);
  if (py::isinstance<py::str>(tf)) return resolve_transfer_function(tf.cast<std::string>(), volume);
  if (py::isinstance<TransferFunction>(tf)) return tf.cast<TransferFunction>();
  throw py::type_error("tf: expected a TransferFunction, a preset name, a ParaView JSON path, 'auto' or None");
}

// ---- images ----------------------------------------------------------------

// An (H, W, 4) float32 array over the image's pixels (moved, not copied).
py::array image_array(Image&& image) {
  auto* pixels = new std::vector<glm::vec4>(std::move(image.pixels));
  py::capsule owner(pixels, [](void* p) { delete static_cast<std::vector<glm::vec4>*>(p); });
  return py::array_t<float>({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(4)},
                            reinterpret_cast<const float*>(pixels->data()), owner);
}

// An (H, W, 4) or (H, W, 3) array (alpha 1) as an Image.
Image image_from_array(const py::object& object, const char* what) {
  const py::array_t<float, py::array::c_style | py::array::forcecast> a(object);
  if (a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4))
    throw_bad_input(what, "expected an (height, width, 4) or (height, width, 3) array");
  Image image(int(a.shape(1)), int(a.shape(0)), glm::vec4(1.0f));
  const float* p = a.data();
  const size_t channels = size_t(a.shape(2));
  for (size_t i = 0; i < image.pixels.size(); ++i)
    for (size_t c = 0; c < channels; ++c) image.pixels[i][int(c)] = p[i * channels + c];
  return image;
}

glm::vec3 background_arg(const std::vector<double>& b) {
  if (b.size() != 3) throw_usage("background", "needs 3 values (r, g, b)");
  for (double v : b)
    if (!(v >= 0 && v <= 1)) throw_usage("background", "components must be in [0, 1]");
  return {float(b[0]), float(b[1]), float(b[2])};
}

// ---- rendering -------------------------------------------------------------

FrameParams frame_params(const std::string& mode, double azimuth, double elevation, double zoom, bool perspective,
                         int width, int height, bool shading, bool mip, bool preintegrated,
                         const std::optional<int64_t>& slices, const std::optional<double>& sample_distance,
                         const std::string& framebuffer, bool skip, bool count_samples, int frames,
                         const std::vector<double>& iso, const std::vector<double>& iso_color, bool surface_alone) {
  FrameParams p;
  p.mode = parse_render_mode(mode, "mode");
  p.surface.isovalues = iso;
  p.surface.volume = !surface_alone;
  if (iso_color.size() != 3) throw_usage("iso_color", "needs 3 values (r, g, b)");
  p.surface.color = glm::dvec3(iso_color[0], iso_color[1], iso_color[2]);
  if (surface_alone && iso.empty()) throw_usage("mode", "surface needs iso");
  p.camera = CameraParams{azimuth, elevation, zoom, perspective, width, height};
  p.render.shading = shading;
  p.render.mip = mip;
  p.render.preintegrated = preintegrated;
  if (slices) {
    if (*slices < 1) throw_usage("slices", "must be >= 1");
    p.render.slices = *slices;
  }
  if (sample_distance) {
    if (!(*sample_distance > 0)) throw_usage("sample_distance", "must be > 0");
    p.render.sample_distance = *sample_distance;
  }
  p.render.framebuffer = parse_framebuffer_format(framebuffer, "framebuffer");
  p.render.skip_empty_space = p.render.early_termination = skip;
  p.render.count_samples = count_samples;
  p.frames = frames;
  return p;
}

// What `lamina render --json` reports about a frame.
py::dict frame_report(const Frame& frame, const FrameParams& params, const Volume& volume, const TransferFunction& tf,
                      const Context* context) {
  py::dict d;
  d["mode"] = std::string(to_string(frame.mode));
  d["volume"] = volume.source;
  d["tf"] = tf.name;
  d["width"] = params.camera.width;
  d["height"] = params.camera.height;
  d["frames"] = params.frames;
  d["sample_distance"] = frame.stats.sample_distance;
  d["frame_ms"] = py::dict(py::arg("median") = frame.frame_ms.median, py::arg("min") = frame.frame_ms.min,
                           py::arg("max") = frame.frame_ms.max);
  d["covered_fraction"] = covered_fraction(frame.image);
  if (!context) {
    d["backend"] = "cpu";
    d["slices"] = py::none();
    return d;
  }
  const FrameStats& s = frame.stats;
  d["backend"] = std::string(to_string(context->backend()));
  d["gl_renderer"] = context->gl_renderer();
  d["gl_version"] = context->gl_version();
  d["slices"] = s.slices;
  py::dict work;
  work["polygon_vertices"] = s.polygon_vertices;
  work["triangles"] = s.triangles;
  work["slab_polygons"] = s.slab_polygons;
  work["samples"] = s.samples;
  work["draw_calls"] = s.draw_calls;
  work["bricks_drawn"] = s.bricks_drawn;
  work["bricks_total"] = s.bricks_total;
  work["fragments_shaded"] = s.fragments_shaded;
  work["samples_skipped"] = s.samples_skipped;
  work["splats"] = s.splats;
  work["texture_bytes"] = s.texture_bytes;
  work["pages_resident"] = s.pages_resident;
  work["pages_uploaded"] = s.pages_uploaded;
  work["page_runs"] = s.page_runs;
  d["work"] = work;
  return d;
}

class Renderer;
std::set<Renderer*>& live_renderers() {
  static std::set<Renderer*> renderers;
  return renderers;
}

// A GL context and the volumes uploaded to it, kept across render() calls.
class Renderer {
 public:
  explicit Renderer(const std::optional<std::string>& backend) {
    const std::optional<Backend> b = parse_backend(backend.value_or("auto"), "backend");
    {
      py::gil_scoped_release release;
      session_ = std::make_unique<RenderSession>(b);
    }
    live_renderers().insert(this);
  }
  ~Renderer() {
    live_renderers().erase(this);
    close();
  }

  // Frees the context and every uploaded volume now (also at interpreter exit).
  void close() {
    if (!session_) return;
    py::gil_scoped_release release;
    session_.reset();
  }
  bool closed() const { return !session_; }

  py::array render(const std::shared_ptr<Volume>& volume, const py::object& tf, const FrameParams& params) {
    const Context& context = session();
    const TransferFunction function = tf_argument(tf, *volume);
    Frame frame;
    {
      py::gil_scoped_release release;
      frame = session_->render(volume, function, params);
    }
    last_stats_ = frame_report(frame, params, *volume, function, params.mode == RenderMode::reference ? nullptr : &context);
    return image_array(std::move(frame.image));
  }

  const Context& session() const {
    if (!session_) throw std::runtime_error("lamina.Renderer: the renderer is closed");
    return session_->context();
  }
  size_t volumes_held() const {
    if (!session_) return 0;
    // The session's lock may be held by a render that needs the GIL to free a volume.
    py::gil_scoped_release release;
    return session_->volumes_held();
  }
  py::dict last_stats() const { return last_stats_; }

 private:
  std::unique_ptr<RenderSession> session_;
  py::dict last_stats_;
};

void close_all_renderers() {
  for (Renderer* r : live_renderers()) r->close();
}

}  // namespace

}  // namespace lamina::python

using namespace lamina;
using namespace lamina::python;

PYBIND11_MODULE(_lamina, m) {
  m.doc() = "lamina's C++ library; use the lamina package";

  g_error = PyErr_NewExceptionWithDoc("lamina.Error",
                                      "Bad input (a file, transfer function, parameter): the one-line message "
                                      "`lamina` prints, naming the file or parameter and the problem.",
                                      PyExc_ValueError, nullptr);
  g_gl_error = PyErr_NewExceptionWithDoc("lamina.GLError", "A GL context, capability or call that failed.",
                                         PyExc_RuntimeError, nullptr);
  m.add_object("Error", py::handle(g_error));
  m.add_object("GLError", py::handle(g_gl_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(e.kind == ErrorKind::gl ? g_gl_error : g_error, e.what());
    }
  });

  py::class_<Volume, std::shared_ptr<Volume>>(m, "Volume", R"doc(
A regular grid of scalar samples placed in world space (SPEC 1).

Volume(array, spacing=(1, 1, 1), origin=(0, 0, 0), direction=None,
       rescale_slope=1, rescale_intercept=0, name="array")

array: 3D numpy array in (z, y, x) order (x varies fastest), of dtype uint8,
int8, uint16, int16, uint32, int32 or float32. A C-contiguous array in native
byte order is NOT copied: the Volume views its memory and keeps it alive, so
do not write to the array afterwards (the data range and uploaded textures
are computed once). Any other array is copied once: a non-contiguous or
byte-swapped one, float64 (converted to float32, as the file readers do) and
bool (to uint8); volume.notes says so.
spacing, origin: (x, y, z) in world units; origin is the world position of
sample (0, 0, 0), as in a NRRD, NIfTI or VTI header.
direction: 3x3, its columns the world directions of the x, y, z axes.
Non-finite float values are rejected (lamina.Error).
)doc")
      .def(py::init(&volume_from_array), py::arg("array"), py::arg("spacing") = std::vector<double>{1, 1, 1},
           py::arg("origin") = std::vector<double>{0, 0, 0}, py::arg("direction") = py::none(),
           py::arg("rescale_slope") = 1.0, py::arg("rescale_intercept") = 0.0, py::arg("name") = "array")
      .def_property_readonly("dims", [](const Volume& v) { return py::make_tuple(v.dims.x, v.dims.y, v.dims.z); },
                             "samples along (x, y, z)")
      .def_property_readonly("shape", [](const Volume& v) { return py::make_tuple(v.dims.z, v.dims.y, v.dims.x); },
                             "the array shape (z, y, x)")
      .def_property_readonly("dtype", [](const Volume& v) { return numpy_name(v.type); })
      .def_property_readonly("spacing", [](const Volume& v) { return py::make_tuple(v.spacing.x, v.spacing.y, v.spacing.z); })
      .def_property_readonly("origin",
                             [](const Volume& v) {
                               const glm::dvec3 o = v.origin + v.direction * (0.5 * v.spacing);
                               return py::make_tuple(o.x, o.y, o.z);
                             },
                             "world position of sample (0, 0, 0)")
      .def_property_readonly("direction",
                             [](const Volume& v) {
                               py::array_t<double> d({3, 3});
                               for (int row = 0; row < 3; ++row)
                                 for (int col = 0; col < 3; ++col) d.mutable_at(row, col) = v.direction[col][row];
                               return d;
                             })
      .def_property_readonly("rescale_slope", [](const Volume& v) { return v.rescale_slope; })
      .def_property_readonly("rescale_intercept", [](const Volume& v) { return v.rescale_intercept; })
      .def_property_readonly("data_range",
                             [](const Volume& v) {
                               const ValueRange r = data_range(v);
                               return py::make_tuple(r.min, r.max);
                             },
                             "(min, max) of the data values (after the rescale)")
      .def_property_readonly("source", [](const Volume& v) { return v.source; })
      .def_property_readonly("notes", [](const Volume& v) { return v.notes; })
      .def_property_readonly("shares_memory", [](const Volume& v) { return v.voxels.is_view(); },
                             "True when the voxels are a numpy array's memory or a mapping of the file (no copy "
                             "was made)")
      .def_property_readonly("mapped", [](const Volume& v) { return v.voxels.mapping() != nullptr; },
                             "True when the voxels are a read-only mapping of the file (or of its cache entry)")
      .def_property_readonly("array", &voxel_array, "the stored voxels, a read-only (z, y, x) array (no copy)")
      .def("voxel_sha256", &voxel_sha256, "sha256 of the stored voxel bytes (hex)")
      .def("__repr__", [](const Volume& v) {
        return "<lamina.Volume " + v.source + " " + std::to_string(v.dims.x) + "x" + std::to_string(v.dims.y) + "x" +
               std::to_string(v.dims.z) + " " + numpy_name(v.type) + ">";
      });

  m.def("read_volume", &load_volume, py::arg("path"), py::arg("raw_dims") = py::none(),
        py::arg("raw_type") = py::none(), py::arg("raw_spacing") = std::vector<double>{1, 1, 1},
        py::arg("raw_big_endian") = false, py::arg("array") = "", py::arg("component") = py::none(),
        py::arg("series") = py::none(), py::arg("level") = 0, py::arg("channel") = -1, py::arg("time") = -1,
        "Reads .nrrd, .nhdr, .nii, .nii.gz, .vti, .pvti, .vtk, OME-Zarr or a Zarr array (a folder or .zarr),\n"
        "HDF5 (FILE.h5 or FILE.h5:/path/to/dataset), a DICOM folder or file, raw (with raw_dims and raw_type)\n"
        "or phantom:NAME. array / component: which array of a VTK file (default: the active scalars; a vector's\n"
        "magnitude unless component=N); series: which series of a DICOM folder (index or UID); level, channel,\n"
        "time: the OME-Zarr multiscale level and the c and t index (default 0).");
  m.def("convert", &convert_volume, py::arg("input"), py::arg("output"), py::arg("chunk") = 64,
        py::arg("compressor") = "blosc-zstd", py::arg("clevel") = 5, py::arg("levels") = 0, py::arg("memory_mb") = 0,
        py::arg("level") = 0, py::arg("channel") = -1, py::arg("time") = -1,
        "Writes the volume file `input` (any format read_volume reads) as OME-Zarr 0.4 at `output`, streaming\n"
        "slab by slab: chunk samples per chunk side, compressor blosc-zstd, blosc-lz4, zstd, zlib, gzip, lz4 or\n"
        "none, levels of the 2x2x2-mean pyramid (0: down to 64 samples). Returns what was written.");
  m.def("phantom_names", &phantom_names);
  m.def(
      "_isosurface",
      [](const std::shared_ptr<Volume>& volume, const std::vector<double>& levels, bool face_normals, int threads) {
        isosurface_params params;
        params.isovalues = levels;
        params.normals = face_normals ? surface_normals::faces : surface_normals::gradient;
        params.threads = threads;
        surface_mesh mesh;
        {
          py::gil_scoped_release release;
          mesh = extract_isosurface(*volume, params);
        }
        const py::ssize_t nv = py::ssize_t(mesh.positions.size()), nf = py::ssize_t(mesh.triangles.size());
        py::array_t<float> vertices({nv, py::ssize_t(3)}), normals({nv, py::ssize_t(3)});
        py::array_t<uint32_t> faces({nf, py::ssize_t(3)});
        if (nv) std::memcpy(vertices.mutable_data(), mesh.positions.data(), size_t(nv) * 12);
        if (nv) std::memcpy(normals.mutable_data(), mesh.normals.data(), size_t(nv) * 12);
        if (nf) std::memcpy(faces.mutable_data(), mesh.triangles.data(), size_t(nf) * 12);
        return py::make_tuple(vertices, faces, normals);
      },
      py::arg("volume"), py::arg("levels"), py::arg("face_normals") = false, py::arg("threads") = 0);

  py::class_<TransferFunction>(m, "TransferFunction", R"doc(
A transfer function (SPEC 2), evaluated exactly as VTK does.

TransferFunction(colors, opacities, color_space="RGB", opacity_unit_distance=None, name="points")

colors: [(x, r, g, b), ...]; opacities: [(x, alpha), ...] or
[(x, alpha, midpoint, sharpness), ...], each sorted by x. Checked with the
rules of a ParaView preset file (lamina.Error names the problem).
Presets, files and "auto": lamina.transfer_function(spec, volume).
)doc")
      .def(py::init(&tf_from_points), py::arg("colors"), py::arg("opacities"), py::arg("color_space") = "RGB",
           py::arg("opacity_unit_distance") = py::none(), py::arg("name") = "points")
      .def_property_readonly("name", [](const TransferFunction& tf) { return tf.name; })
      .def_property_readonly("colors",
                             [](const TransferFunction& tf) {
                               py::list l;
                               for (const ColorPoint& p : tf.colors) l.append(py::make_tuple(p.x, p.rgb.x, p.rgb.y, p.rgb.z));
                               return l;
                             })
      .def_property_readonly("opacities",
                             [](const TransferFunction& tf) {
                               py::list l;
                               for (const OpacityPoint& p : tf.opacities)
                                 l.append(py::make_tuple(p.x, p.alpha, p.midpoint, p.sharpness));
                               return l;
                             })
      .def_property_readonly("color_space", [](const TransferFunction& tf) { return std::string(color_space_name(tf.color_space)); })
      .def_property_readonly("opacity_unit_distance",
                             [](const TransferFunction& tf) { return tf.opacity_unit_distance; })
      .def("opacity", [](const TransferFunction& tf, double x) { return opacity_at(tf, x); }, py::arg("x"))
      .def("color",
           [](const TransferFunction& tf, double x) {
             const glm::dvec3 c = color_at(tf, x);
             return py::make_tuple(c.x, c.y, c.z);
           },
           py::arg("x"))
      .def("to_json", [](const TransferFunction& tf) { return to_json(tf); }, "ParaView preset JSON")
      .def("save", [](const TransferFunction& tf, const std::string& path) { save_transfer_function(path, tf); },
           py::arg("path"))
      .def("__repr__", [](const TransferFunction& tf) { return "<lamina.TransferFunction " + tf.name + ">"; });

  m.def(
      "transfer_function",
      [](const std::string& spec, const Volume& volume, const py::object& opacity, bool absolute) {
        PlacementParams placement;
        placement.absolute = absolute;
        if (py::isinstance<py::str>(opacity)) {
          placement.opacity = resolve_opacity(opacity.cast<std::string>(), "opacity");
        } else if (!opacity.is_none()) {
          for (const auto& point : opacity.cast<std::vector<std::vector<double>>>()) {
            if (point.size() != 2 && point.size() != 4)
              throw_usage("opacity", "a point is (x, alpha) or (x, alpha, midpoint, sharpness)");
            placement.opacity.push_back({point[0], point[1], point.size() == 4 ? point[2] : 0.5,
                                         point.size() == 4 ? point[3] : 0.0});
          }
        }
        return resolve_transfer_function(spec, volume, placement);
      },
      py::arg("spec"), py::arg("volume"), py::arg("opacity") = py::none(), py::arg("absolute") = false,
      "A preset name, a ParaView preset JSON file (FILE:NAME picks one of a collection) or 'auto', placed on\n"
      "`volume` as ParaView applies presets (an empty spec: the default). opacity: points [(x, alpha), ...] in\n"
      "data values, or a spec 'X:A,...' / 'FILE[:NAME]' (its Points), replacing the preset's own or ParaView's\n"
      "default ramp; absolute=True keeps a colour map's own x values.");
  m.def("load_transfer_function", &load_transfer_function, py::arg("path"));
  m.def("parse_transfer_function", &parse_transfer_function, py::arg("json"), py::arg("source") = "json");
  m.def("preset_names", &preset_names);

  py::class_<Renderer>(m, "Renderer", R"doc(
An offscreen GL context that keeps uploaded volumes across render() calls.

Renderer(backend=None)   # "egl", "osmesa", or None: EGL where it works, else OSMesa

A volume is uploaded the first time it is rendered and kept while the Volume
lives; the transfer-function table is rebuilt only when the function changes.
close() (or leaving a `with` block) frees the context at once.
)doc")
      .def(py::init<const std::optional<std::string>&>(), py::arg("backend") = py::none())
      .def("_render", &Renderer::render)
      .def("close", &Renderer::close)
      .def_property_readonly("closed", &Renderer::closed)
      .def_property_readonly("backend", [](const Renderer& r) { return std::string(to_string(r.session().backend())); })
      .def_property_readonly("gl_renderer", [](const Renderer& r) { return r.session().gl_renderer(); })
      .def_property_readonly("gl_version", [](const Renderer& r) { return r.session().gl_version(); })
      .def_property_readonly("platform", [](const Renderer& r) { return r.session().platform(); })
      .def_property_readonly("volumes_held", &Renderer::volumes_held)
      .def_property_readonly("last_stats", &Renderer::last_stats,
                             "what `lamina render --json` reports about the last frame (a dict)");

  py::class_<FrameParams>(m, "_FrameParams");
  m.def("_frame_params", &frame_params, py::arg("mode"), py::arg("azimuth"), py::arg("elevation"), py::arg("zoom"),
        py::arg("perspective"), py::arg("width"), py::arg("height"), py::arg("shading"), py::arg("mip"),
        py::arg("preintegrated"), py::arg("slices"), py::arg("sample_distance"), py::arg("framebuffer"),
        py::arg("skip"), py::arg("count_samples"), py::arg("frames"), py::arg("iso"), py::arg("iso_color"),
        py::arg("surface_alone"));
  m.def("_reference", [](const std::shared_ptr<Volume>& volume, const py::object& tf, const FrameParams& params) {
    const TransferFunction function = tf_argument(tf, *volume);
    Frame frame;
    {
      py::gil_scoped_release release;
      frame = render_reference_frame(*volume, function, params);
    }
    return image_array(std::move(frame.image));
  });
  m.def("_close_all_renderers", &close_all_renderers);

  m.def("compare",
        [](const py::object& a, const py::object& b, std::optional<bool> include_alpha) {
          const Image test = image_from_array(a, "compare: a");
          const Image reference = image_from_array(b, "compare: b");
          const bool both_rgba = py::array(a).shape(2) == 4 && py::array(b).shape(2) == 4;
          const ErrorMetrics e = compare_images(test, reference, {.include_alpha = include_alpha.value_or(both_rgba)});
          py::dict d;
          d["rmse"] = e.rmse;
          d["max_abs"] = e.max_abs;
          d["p99"] = e.p99;
          d["psnr"] = e.psnr;
          return d;
        },
        py::arg("a"), py::arg("b"), py::arg("include_alpha") = py::none(),
        "SPEC 5 error of image a against reference b: {'rmse', 'max_abs', 'p99', 'psnr'} in [0, 1] units.\n"
        "Alpha counts when both are (H, W, 4) (include_alpha overrides); psnr is inf for identical images.");
  m.def("write_png",
        [](const std::string& path, const py::object& image, const std::vector<double>& background) {
          write_png(path, image_from_array(image, path.c_str()), background_arg(background));
        },
        py::arg("path"), py::arg("image"), py::arg("background") = std::vector<double>{0, 0, 0},
        "8-bit PNG of the premultiplied image over `background` (SPEC 5).");
  m.def("write_pfm",
        [](const std::string& path, const py::object& image, const std::vector<double>& background) {
          write_pfm(path, image_from_array(image, path.c_str()), background_arg(background));
        },
        py::arg("path"), py::arg("image"), py::arg("background") = std::vector<double>{0, 0, 0},
        "float RGB PFM of the image over `background`, as `lamina render --out-float` writes it.");
  m.def("encode_png",
        [](const py::object& image, const std::vector<double>& background) {
          return py::bytes(encode_png(image_from_array(image, "image"), background_arg(background)));
        },
        py::arg("image"), py::arg("background") = std::vector<double>{0, 0, 0});
  m.def("read_image", [](const std::string& path) { return image_array(read_image(path)); }, py::arg("path"),
        ".pfm or .png as an (H, W, 4) float32 array, row 0 at the top, alpha 1.");
}
