#include "lamina/shearwarp/compositing.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <limits>
#include <vector>

#include "lamina/common/parallel.h"
#include "lamina/shearwarp/voxel_access.h"

namespace lamina {

namespace {

// A pixel is opaque, and its ray ended, once the rest of the ray could add
// at most this much (slice3d's termination threshold).
constexpr float kTerminalOpacity = 1.0f - 1.0f / 4096.0f;

// Intermediate scanlines per band: a band is composited plane by plane, so
// its voxels and pixels stay in cache across the planes (tuned by
// `lamina bench --modes shear-warp`).
constexpr int kBandRows = 16;

// Four floats in one SIMD register (GCC and Clang vector extensions), for
// the table reads, the blend and the warp's filter taps; loads and stores
// go through memcpy because an image's pixels are aligned to 4 bytes only.
using Pixel4 = float __attribute__((vector_size(16)));
inline Pixel4 load(const glm::vec4* p) {
  Pixel4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(glm::vec4* p, const Pixel4& v) { std::memcpy(p, &v, sizeof v); }

// Fixed point with 32 fractional bits, for coordinates stepped along a row
// (truncated: an error under 2^-32 of a pixel).
constexpr double kFixedOne = 4294967296.0;
inline int64_t to_fixed(double x) { return int64_t(x * kFixedOne); }

// Sample coordinate x (voxel index units: sample i at i) along an axis of n
// samples, clamped to the edge samples as SPEC 1's reconstruction is: the
// cell (lower sample) and the weight of the upper one.
struct AxisSample {
  int cell = 0;
  float weight = 0;
};
inline AxisSample axis_sample(double x, int n) {
  const double c = std::clamp(x, 0.0, double(n - 1));
  const int i = std::min(int(c), std::max(n - 2, 0));
  return {i, float(c - i)};
}

// Links along an intermediate scanline from each pixel to the next one that
// is not yet opaque (Lacroute's opaque-pixel runs), with path compression.
class OpenPixels {
 public:
  explicit OpenPixels(int width) : next_(size_t(width) + 1) {
    for (int a = 0; a <= width; ++a) next_[size_t(a)] = a;
  }
  int find(int a) {
    int r = a;
    while (next_[size_t(r)] != r) r = next_[size_t(r)];
    while (next_[size_t(a)] != r) {
      const int t = next_[size_t(a)];
      next_[size_t(a)] = r;
      a = t;
    }
    return r;
  }
  void close(int a) { next_[size_t(a)] = a + 1; }

 private:
  std::vector<int> next_;
};

// The trilinear stencil of one sample in the volume's own axes.
struct Stencil {
  size_t base = 0;
  size_t du = 0, dv = 0, dw = 0;  // index steps to the upper neighbours along u, v, w (0 on 1-sample axes)
  float fu = 0, fv = 0, fw = 0;
};

template <typename T>
inline float trilinear(const T* v, const Stencil& s) {
  auto at = [&](size_t o) { return float(v[s.base + o]); };
  auto lerp = [](float a, float b, float f) { return a + (b - a) * f; };
  const float c00 = lerp(at(0), at(s.du), s.fu), c10 = lerp(at(s.dv), at(s.dv + s.du), s.fu);
  const float c01 = lerp(at(s.dw), at(s.dw + s.du), s.fu), c11 = lerp(at(s.dw + s.dv), at(s.dw + s.dv + s.du), s.fu);
  return lerp(lerp(c00, c10, s.fv), lerp(c01, c11, s.fv), s.fw);
}

// The table read with linear filtering at fractional entry index t (clamped).
inline glm::vec4 table_lookup(const std::vector<glm::vec4>& entries, float t) {
  const int last = int(entries.size()) - 1;
  const float c = std::clamp(t, 0.0f, float(last));
  const int i = std::min(int(c), std::max(last - 1, 0));
  const float f = c - float(i);
  const glm::vec4& a = entries[size_t(i)];
  const glm::vec4& b = entries[size_t(std::min(i + 1, last))];
  return a + (b - a) * f;
}

// The central-difference gradient of SPEC 3 at sample (x, y, z), in data values per world unit.
template <typename T>
glm::vec3 sample_gradient(const T* v, const glm::ivec3& n, const glm::vec3& inv_two_spacing, float slope, int x, int y,
                          int z) {
  const size_t nx = size_t(n.x), nxy = nx * size_t(n.y);
  auto value = [&](int i, int j, int k) { return float(v[size_t(i) + nx * size_t(j) + nxy * size_t(k)]); };
  const float gx = value(std::min(x + 1, n.x - 1), y, z) - value(std::max(x - 1, 0), y, z);
  const float gy = value(x, std::min(y + 1, n.y - 1), z) - value(x, std::max(y - 1, 0), z);
  const float gz = value(x, y, std::min(z + 1, n.z - 1)) - value(x, y, std::max(z - 1, 0));
  return glm::vec3(gx, gy, gz) * inv_two_spacing * slope;
}

template <typename T>
class ScanlineCompositor {
 public:
  ScanlineCompositor(const CompositeParams& p, const T* values) : p_(p), v_(p.view), values_(values) {
    const AxisFrame& f = v_->axes;
    const glm::ivec3 n = v_->dims;
    const size_t stride[3] = {1, size_t(n.x), size_t(n.x) * size_t(n.y)};
    nu_ = n[f.u];
    nv_ = n[f.v];
    nw_ = n[f.w];
    su_ = stride[f.u];
    sv_ = stride[f.v];
    sw_ = stride[f.w];
    const Volume& vol = *p.volume;
    // Table coordinate of a stored value: (slope s + intercept - range.min) / width * (size - 1).
    const TransferTable& table = *p.table;
    const double width = table.range.width();
    const double per_value = width > 0 ? double(table.size() - 1) / width : 0.0;
    const double refine = p.corrected ? double(p.corrected->refine) : 1.0;
    scale_ = float(vol.rescale_slope * per_value * refine);
    offset_ = float((vol.rescale_intercept - table.range.min) * per_value * refine);
    inv_two_spacing_ = glm::vec3(0.5 / vol.spacing);
    slope_ = float(vol.rescale_slope);
  }

  // Composites every plane into intermediate scanlines [b0, b1), plane by
  // plane (front to back) over the band, so each plane's voxels are read
  // once per band in memory order; returns the samples taken.
  int64_t band(int b0, int b1, Image& image) {
    const ShearWarpView& view = *v_;
    const int width = view.width, rows = b1 - b0;
    const size_t pixels = size_t(rows) * size_t(width);
    // Perspective rays differ per pixel: their stretch between planes and direction.
    if (view.perspective) {
      stretch_.resize(pixels);
      light_.resize(pixels);
      for (int b = b0; b < b1; ++b)
        for (int a = 0; a < width; ++a) {
          glm::dvec3 dir;
          double stretch = 0;
          view.pixel_ray(a, b, dir, stretch);
          const size_t i = size_t(b - b0) * size_t(width) + size_t(a);
          stretch_[i] = float(stretch);
          light_[i] = glm::vec3(dir);
        }
    }
    if (p_.mip) maximum_.assign(pixels, -std::numeric_limits<float>::infinity());
    std::vector<OpenPixels> open(size_t(rows), OpenPixels{width});
    int64_t samples = 0;
    const int64_t planes = view.planes();
    for (int64_t step = 0; step < planes; ++step) {
      const int64_t plane = view.order > 0 ? view.first_plane + step : view.last_plane - step;
      const double w = view.plane_w(plane);
      const PlaneMap m = view.plane_map(w);
      for (int b = b0; b < b1; ++b) {
        select_row(b - b0, width);
        samples += plane_scanline(b, w, m, open[size_t(b - b0)], &image.at(0, b));
      }
    }
    if (p_.mip)
      for (int b = b0; b < b1; ++b) {
        select_row(b - b0, width);
        classify_maximum(&image.at(0, b), width);
      }
    return samples;
  }

 private:
  // Points the per-pixel scratch (perspective rays, MIP maxima) at row r of the band.
  void select_row(int r, int width) {
    const size_t offset = size_t(r) * size_t(width);
    stretch_row_ = stretch_.empty() ? nullptr : stretch_.data() + offset;
    light_row_ = light_.empty() ? nullptr : light_.data() + offset;
    maximum_row_ = maximum_.empty() ? nullptr : maximum_.data() + offset;
  }

  // Composites the plane at w into intermediate scanline b.
  int64_t plane_scanline(int b, double w, const PlaneMap& m, OpenPixels& open, glm::vec4* out) {
    const ShearWarpView& view = *v_;
    const int width = view.width;
    int64_t samples = 0;
    const double v = m.shift.y + m.scale * view.pixel_point(0, b).y;
    if (v < 0 || v > nv_) return 0;
    const AxisSample sv = axis_sample(v - 0.5, nv_), sw = axis_sample(w - 0.5, nw_);
    // Pixel a of the scanline is at u = u0 + a du on this plane.
    Plane plane_row;
    plane_row.u0 = m.shift.x + m.scale * view.q0.x;
    plane_row.du = m.scale * view.pixel.x;
    plane_row.v = sv;
    plane_row.w = sw;
    int lo = int(std::max(0.0, std::ceil((0.0 - plane_row.u0) / plane_row.du)));
    int hi = int(std::min(double(width - 1), std::floor((double(nu_) - plane_row.u0) / plane_row.du)));
    if (lo > hi || (p_.early_termination && !p_.mip && open.find(lo) > hi)) return 0;
    if (p_.mip || !p_.runs) return span(plane_row, lo, hi, open, out);
    // The runs of non-transparent cells on this scanline of cells, as pixel
    // spans (one pixel wider on each side, so rounding never drops a sample
    // of a visible cell; a pixel is composited once per plane).
    const AxisRuns& runs = *p_.runs;
    const size_t s = size_t(sv.cell) + size_t(p_.cells[view.axes.v]) * size_t(sw.cell);
    const int last_cell = p_.cells[view.axes.u] - 1;
    int done = lo - 1;
    for (uint32_t r = runs.offsets[s]; r < runs.offsets[s + 1]; ++r) {
      const int first = runs.runs[2 * size_t(r)], last = runs.runs[2 * size_t(r) + 1];
      // Cell c holds sample coordinates [c, c + 1), u = x + 0.5; the edge cells reach the box faces.
      const double u_lo = first == 0 ? -1e30 : first + 0.5, u_hi = last == last_cell ? 1e30 : last + 1.5;
      const int a0 = std::max({lo, done + 1, int(std::max(-1.0, std::ceil((u_lo - plane_row.u0) / plane_row.du)) - 1)});
      const int a1 = std::min(hi, int(std::min(double(width), std::ceil((u_hi - plane_row.u0) / plane_row.du))));
      if (a0 > a1) continue;
      samples += span(plane_row, a0, a1, open, out);
      done = a1;
    }
    return samples;
  }

  struct Plane {
    double u0 = 0, du = 1;
    AxisSample v, w;
  };

  // Composites pixels [a0, a1] of one plane, skipping those already opaque.
  int64_t span(const Plane& plane, int a0, int a1, OpenPixels& open, glm::vec4* out) {
    if (p_.corrected && !p_.shading && !p_.mip)
      return p_.early_termination ? span_classified<true>(plane, a0, a1, open, out)
                                  : span_classified<false>(plane, a0, a1, open, out);
    int64_t samples = 0;
    const bool terminate = p_.early_termination && !p_.mip;
    Stencil st;
    st.dv = nv_ > 1 ? sv_ : 0;
    st.dw = nw_ > 1 ? sw_ : 0;
    st.fv = plane.v.weight;
    st.fw = plane.w.weight;
    const size_t row = size_t(plane.v.cell) * sv_ + size_t(plane.w.cell) * sw_;
    for (int a = terminate ? open.find(a0) : a0; a <= a1; a = terminate ? open.find(a + 1) : a + 1) {
      const AxisSample su = axis_sample(plane.u0 + a * plane.du - 0.5, nu_);
      st.base = row + size_t(su.cell) * su_;
      st.du = nu_ > 1 ? su_ : 0;
      st.fu = su.weight;
      const float value = trilinear(values_, st);
      ++samples;
      if (p_.mip) {
        maximum_row_[a] = std::max(maximum_row_[a], value);
        continue;
      }
      glm::vec4 sample;
      const float t = value * scale_ + offset_;
      if (p_.corrected) {
        sample = table_lookup(p_.corrected->entries, t);
      } else {
        const glm::vec4 e = table_lookup(p_.table->entries, t);
        const float alpha = -std::expm1(-e.w * stretch_row_[a]);
        sample = glm::vec4(glm::vec3(e) * alpha, alpha);
      }
      if (!(sample.w > 0)) continue;
      if (p_.shading) sample = shade(sample, st, su.cell, plane, a);
      glm::vec4& c = out[a];
      c += (1.0f - c.w) * sample;
      if (terminate && c.w >= kTerminalOpacity) open.close(a);
    }
    return samples;
  }

  // The frame most views are (orthographic, unshaded, not MIP): span's work
  // with the plane's four rows of voxels blended once per column of cells
  // with their (v, w) weights, the samples' u stepped in fixed point along
  // the span, the one corrected table read: its nearest entry, since the
  // table is refined (opacity_correction.h) so that an entry stands for
  // values at most half a refined step away.
  template <bool terminate>
  int64_t span_classified(const Plane& plane, int a0, int a1, OpenPixels& open, glm::vec4* out) {
    const T* r00 = values_ + size_t(plane.v.cell) * sv_ + size_t(plane.w.cell) * sw_;
    const T* r10 = r00 + (nv_ > 1 ? sv_ : 0);
    const T* r01 = r00 + (nw_ > 1 ? sw_ : 0);
    const T* r11 = r10 + (nw_ > 1 ? sw_ : 0);
    const float fv = plane.v.weight, fw = plane.w.weight;
    const float w00 = (1 - fv) * (1 - fw), w10 = fv * (1 - fw), w01 = (1 - fv) * fw, w11 = fv * fw;
    const int last_cell = std::max(nu_ - 2, 0);
    const glm::vec4* entries = p_.corrected->entries.data();
    const float last_entry = float(p_.corrected->entries.size() - 1);
    // Pixel a's sample is at x = u0 + a du - 0.5 (clamped to the edge
    // samples), in fixed point with 32 fractional bits from pixel a0 on.
    const int64_t x0 = to_fixed(plane.u0 + a0 * plane.du - 0.5), dx = to_fixed(plane.du);
    const int64_t last_x = int64_t(nu_ - 1) << 32;
    auto cell_at = [&](int a, int64_t& x) {
      x = std::clamp(x0 + int64_t(a - a0) * dx, int64_t(0), last_x);
      return std::min(int(x >> 32), last_cell);
    };
    // Step 1: the (v, w) blend of every column of cells the span reads from
    // its first open pixel on, as table coordinates (scale and offset commute
    // with the u interpolation).
    const int first = terminate ? open.find(a0) : a0;
    if (first > a1) return 0;
    int64_t x = 0;
    const int first_cell = cell_at(first, x), count = cell_at(a1, x) - first_cell + 2;
    columns_.resize(size_t(count));
    for (int k = 0; k < count; ++k) {
      const size_t o = size_t(std::min(first_cell + k, nu_ - 1)) * su_;
      columns_[size_t(k)] =
          (w00 * float(r00[o]) + w10 * float(r10[o]) + w01 * float(r01[o]) + w11 * float(r11[o])) * scale_ + offset_;
    }
    const float* columns = columns_.data();
    // Step 2: the samples, each between two columns, classified and blended.
    int64_t samples = 0;
    for (int a = first; a <= a1; a = terminate ? open.find(a + 1) : a + 1) {
      const int cell = cell_at(a, x);
      const float fu = float(x - (int64_t(cell) << 32)) * float(1.0 / kFixedOne);
      const float* pair = columns + (cell - first_cell);
      const float t = std::clamp(pair[0] + (pair[1] - pair[0]) * fu, 0.0f, last_entry);
      const Pixel4 sample = load(entries + int(t + 0.5f));
      ++samples;
      if (!(sample[3] > 0)) continue;
      Pixel4 c = load(out + a);
      c += (1.0f - c[3]) * sample;
      store(out + a, c);
      if (terminate && c[3] >= kTerminalOpacity) open.close(a);
    }
    return samples;
  }

  // Blinn-Phong with the headlight (SPEC 3) on a premultiplied sample:
  // c alpha (ka + kd n.l) + ks (n.l)^shininess alpha, with the gradient the
  // trilinear blend of the eight corners' central differences.
  glm::vec4 shade(const glm::vec4& sample, const Stencil& st, int cell_u, const Plane& plane, int a) const {
    const AxisFrame& f = v_->axes;
    const glm::ivec3 n = v_->dims;
    glm::vec3 g(0.0f);
    for (int corner = 0; corner < 8; ++corner) {
      const int du = corner & 1, dv = (corner >> 1) & 1, dw = (corner >> 2) & 1;
      glm::ivec3 voxel;
      voxel[f.u] = std::min(cell_u + du, nu_ - 1);
      voxel[f.v] = std::min(plane.v.cell + dv, nv_ - 1);
      voxel[f.w] = std::min(plane.w.cell + dw, nw_ - 1);
      const float weight = (du ? st.fu : 1 - st.fu) * (dv ? st.fv : 1 - st.fv) * (dw ? st.fw : 1 - st.fw);
      if (weight == 0) continue;
      g += weight * sample_gradient(values_, n, inv_two_spacing_, slope_, voxel.x, voxel.y, voxel.z);
    }
    const ShadingParams& sp = p_.shading_params;
    const float length = glm::length(g);
    if (length < p_.gradient_threshold)
      return glm::vec4(glm::vec3(sample) * float(sp.ambient + sp.diffuse), sample.w);
    const glm::vec3 light = v_->perspective ? light_row_[a] : glm::vec3(p_.light);
    // n = -g / |g|, l = -light: n.l = g.light / |g|.
    const float n_dot_l = std::max(0.0f, glm::dot(g, light) / length);
    const float specular = float(sp.specular * std::pow(double(n_dot_l), sp.shininess));
    return glm::vec4(glm::vec3(sample) * float(sp.ambient + sp.diffuse * n_dot_l) + specular * sample.w, sample.w);
  }

  // MIP: the transfer function at each pixel's largest value (SPEC 3).
  void classify_maximum(glm::vec4* out, int width) const {
    for (int a = 0; a < width; ++a) {
      if (maximum_row_[a] == -std::numeric_limits<float>::infinity()) continue;
      const glm::vec4 e = table_lookup(p_.table->entries, maximum_row_[a] * scale_ + offset_);
      const float alpha = float(-std::expm1(-double(e.w) * p_.unit_distance));
      out[a] = glm::vec4(glm::vec3(e) * alpha, alpha);
    }
  }

  const CompositeParams& p_;
  const ShearWarpView* v_;
  const T* values_;
  int nu_ = 1, nv_ = 1, nw_ = 1;
  size_t su_ = 1, sv_ = 1, sw_ = 1;
  float scale_ = 1, offset_ = 0;
  glm::vec3 inv_two_spacing_{0.5f};
  float slope_ = 1;
  std::vector<float> stretch_;
  std::vector<glm::vec3> light_;
  std::vector<float> maximum_;
  std::vector<float> columns_;  // span_classified's (v, w) blends
  const float* stretch_row_ = nullptr;
  const glm::vec3* light_row_ = nullptr;
  float* maximum_row_ = nullptr;
};

// Catmull-Rom weights for the four taps around a point at fraction t past the second.
inline void catmull_rom(float t, float w[4]) {
  const float t2 = t * t, t3 = t2 * t;
  w[0] = 0.5f * (-t3 + 2 * t2 - t);
  w[1] = 0.5f * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5f * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5f * (t3 - t2);
}

// The covered pixels (alpha > 0) of rows [b0, b1).
PixelBounds covered_pixels(const Image& image, int b0, int b1) {
  PixelBounds bounds;
  for (int b = b0; b < b1; ++b) {
    const glm::vec4* row = &image.at(0, b);
    int first = 0, last = image.width - 1;
    while (first <= last && !(row[first].w > 0)) ++first;
    if (first > last) continue;
    while (!(row[last].w > 0)) --last;
    bounds = merged(bounds, {first, b, last, b});
  }
  return bounds;
}

}  // namespace

void composite_intermediate(const CompositeParams& params, Image& image, PixelBounds& covered, int64_t& samples) {
  const ShearWarpView& view = *params.view;
  image.width = view.width;
  image.height = view.height;
  image.pixels.assign(size_t(view.width) * size_t(view.height), glm::vec4(0.0f));
  const int bands = (view.height + kBandRows - 1) / kBandRows;
  std::vector<int64_t> counts(size_t(bands), 0);
  std::vector<PixelBounds> band_bounds(static_cast<size_t>(bands));
  visit_voxels(*params.volume, [&](const auto* values) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(values)>>;
    parallel_for(
        0, bands,
        [&](int64_t band) {
          // One compositor per band keeps the threads' scratch apart.
          ScanlineCompositor<T> compositor(params, values);
          const int b0 = int(band) * kBandRows, b1 = std::min(b0 + kBandRows, view.height);
          counts[size_t(band)] = compositor.band(b0, b1, image);
          band_bounds[size_t(band)] = covered_pixels(image, b0, b1);
        },
        params.threads);
  });
  samples = 0;
  for (int64_t c : counts) samples += c;
  covered = {};
  for (const PixelBounds& b : band_bounds) covered = merged(covered, b);
}

void warp_intermediate(const Image& intermediate, const PixelBounds& covered, const ShearWarpView& view,
                       const Camera& local_camera, WarpFilter filter, int threads, Image& image) {
  image.width = local_camera.width;
  image.height = local_camera.height;
  // Every pixel is written below (zero where no tap is covered), so a
  // reused image needs no clearing.
  image.pixels.resize(size_t(image.width) * size_t(image.height));
  // An orthographic warp is affine: source = s0 + x sx + y sy.
  auto source_at = [&](double x, double y, glm::dvec2& source) {
    return warp_source(view, camera_ray(local_camera, x, y), source);
  };
  glm::dvec2 s0(0.0), sx(0.0), sy(0.0);
  const bool affine = !view.perspective && source_at(0.5, 0.5, s0) && source_at(1.5, 0.5, sx) && source_at(0.5, 1.5, sy);
  sx -= s0;
  sy -= s0;
  // A point reads the taps [i - support + 1, i + support] around i = floor(source).
  // The intermediate image's margin (kWarpMargin zero pixels on every side)
  // makes every point whose taps are not all inside it read zeros only, and
  // so does every point whose taps miss the covered pixels: the pixels are
  // filtered where the taps fit and meet the covered rectangle, without
  // bounds checks, and the others are zero.
  const int iw = intermediate.width, ih = intermediate.height;
  const bool bilinear = filter == WarpFilter::bilinear;
  const int support = bilinear ? 1 : 2;
  const glm::dvec2 lo(std::max(support - 1, covered.x0 - support), std::max(support - 1, covered.y0 - support));
  const glm::dvec2 hi(std::min(iw - support, covered.x1 + support), std::min(ih - support, covered.y1 + support));
  const glm::vec4* pixels = intermediate.pixels.data();
  // The filtered intermediate image at fraction (fa, fb) past pixel (ia, ib).
  auto filtered = [&](int ia, int ib, float fa, float fb) {
    const glm::vec4* p = pixels + size_t(ib) * size_t(iw) + size_t(ia);
    Pixel4 sum;
    if (bilinear) {
      const Pixel4 p00 = load(p), p01 = load(p + 1), p10 = load(p + iw), p11 = load(p + iw + 1);
      const Pixel4 top = p00 + (p01 - p00) * fa, bottom = p10 + (p11 - p10) * fa;
      sum = top + (bottom - top) * fb;
    } else {
      float wa[4], wb[4];
      catmull_rom(fa, wa);
      catmull_rom(fb, wb);
      sum = Pixel4{0, 0, 0, 0};
      for (int j = 0; j < 4; ++j) {
        const glm::vec4* q = p + (j - 1) * iw - 1;
        sum += wb[j] * (wa[0] * load(q) + wa[1] * load(q + 1) + wa[2] * load(q + 2) + wa[3] * load(q + 3));
      }
      const Pixel4 zero{0, 0, 0, 0};
      sum = sum > zero ? sum : zero;
    }
    sum[3] = std::min(sum[3], 1.0f);
    return sum;
  };
  parallel_for(
      0, local_camera.height,
      [&](int64_t y) {
        glm::vec4* out = &image.at(0, int(y));
        // An affine row's pixels whose taps fit: lo <= r + x s < hi along both axes.
        int x0 = 0, x1 = covered.empty() ? -1 : local_camera.width - 1;
        const glm::dvec2 r = s0 + double(y) * sy;
        if (affine)
          for (int k = 0; k < 2; ++k) {
            if (sx[k] == 0) {
              if (!(r[k] >= lo[k] && r[k] < hi[k])) x1 = -1;
              continue;
            }
            const double a = (lo[k] - r[k]) / sx[k], b = (hi[k] - r[k]) / sx[k];
            x0 = std::max(x0, int(std::max(std::floor(std::min(a, b)), -1.0)));
            x1 = std::min(x1, int(std::min(std::ceil(std::max(a, b)), double(local_camera.width))));
          }
        x0 = std::min(x0, local_camera.width);
        std::fill(out, out + x0, glm::vec4(0.0f));
        if (affine && x0 <= x1) {
          // The row's sources in fixed point, 32 fractional bits, stepped by
          // sx (drift under 2^-22 pixels across 16384 pixels); the bounds are
          // whole pixels, so they compare exactly.
          const glm::dvec2 first = r + double(x0) * sx;
          int64_t ua = to_fixed(first.x), ub = to_fixed(first.y);
          const int64_t da = to_fixed(sx.x), db = to_fixed(sx.y);
          const int64_t lo_a = int64_t(lo.x) << 32, lo_b = int64_t(lo.y) << 32;
          const int64_t hi_a = int64_t(hi.x) << 32, hi_b = int64_t(hi.y) << 32;
          for (int x = x0; x <= x1; ++x, ua += da, ub += db) {
            if (!(ua >= lo_a && ub >= lo_b && ua < hi_a && ub < hi_b)) {
              out[x] = glm::vec4(0.0f);
              continue;
            }
            store(out + x, filtered(int(ua >> 32), int(ub >> 32), float(uint32_t(ua)) * float(1.0 / kFixedOne),
                                    float(uint32_t(ub)) * float(1.0 / kFixedOne)));
          }
        } else if (!affine) {
          for (int x = x0; x <= x1; ++x) {
            glm::dvec2 source;
            if (!source_at(x + 0.5, double(y) + 0.5, source) ||
                !(source.x >= lo.x && source.y >= lo.y && source.x < hi.x && source.y < hi.y)) {
              out[x] = glm::vec4(0.0f);
              continue;
            }
            const int ia = int(source.x), ib = int(source.y);
            store(out + x, filtered(ia, ib, float(source.x - ia), float(source.y - ib)));
          }
        }
        std::fill(out + std::max(x1 + 1, x0), out + local_camera.width, glm::vec4(0.0f));
      },
      threads);
}

}  // namespace lamina
