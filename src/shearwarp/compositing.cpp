#include "lamina/shearwarp/compositing.h"

#include <algorithm>
#include <cmath>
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

  // Composites every plane into intermediate scanline b; returns the samples taken.
  int64_t scanline(int b, glm::vec4* out) {
    const ShearWarpView& view = *v_;
    const int width = view.width;
    std::fill(out, out + width, glm::vec4(0.0f));
    // Perspective rays differ per pixel: their stretch between planes and direction.
    if (view.perspective) {
      stretch_.resize(size_t(width));
      light_.resize(size_t(width));
      for (int a = 0; a < width; ++a) {
        glm::dvec3 dir;
        double stretch = 0;
        view.pixel_ray(a, b, dir, stretch);
        stretch_[size_t(a)] = float(stretch);
        light_[size_t(a)] = glm::vec3(dir);
      }
    }
    if (p_.mip) maximum_.assign(size_t(width), -std::numeric_limits<float>::infinity());
    OpenPixels open(width);
    int64_t samples = 0;
    const int64_t planes = view.planes();
    for (int64_t step = 0; step < planes; ++step) {
      const int64_t plane = view.order > 0 ? view.first_plane + step : view.last_plane - step;
      const double w = view.plane_w(plane);
      const PlaneMap m = view.plane_map(w);
      const double v = m.shift.y + m.scale * view.pixel_point(0, b).y;
      if (v < 0 || v > nv_) continue;
      const AxisSample sv = axis_sample(v - 0.5, nv_), sw = axis_sample(w - 0.5, nw_);
      // Pixel a of the scanline is at u = u0 + a du on this plane.
      Plane plane_row;
      plane_row.u0 = m.shift.x + m.scale * view.q0.x;
      plane_row.du = m.scale * view.pixel.x;
      plane_row.v = sv;
      plane_row.w = sw;
      int lo = int(std::max(0.0, std::ceil((0.0 - plane_row.u0) / plane_row.du)));
      int hi = int(std::min(double(width - 1), std::floor((double(nu_) - plane_row.u0) / plane_row.du)));
      if (lo > hi) continue;
      if (p_.mip || !p_.runs) {
        samples += span(plane_row, lo, hi, open, out);
        continue;
      }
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
    }
    if (p_.mip) classify_maximum(out);
    return samples;
  }

 private:
  struct Plane {
    double u0 = 0, du = 1;
    AxisSample v, w;
  };

  // Composites pixels [a0, a1] of one plane, skipping those already opaque.
  int64_t span(const Plane& plane, int a0, int a1, OpenPixels& open, glm::vec4* out) {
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
        maximum_[size_t(a)] = std::max(maximum_[size_t(a)], value);
        continue;
      }
      glm::vec4 sample;
      const float t = value * scale_ + offset_;
      if (p_.corrected) {
        sample = table_lookup(p_.corrected->entries, t);
      } else {
        const glm::vec4 e = table_lookup(p_.table->entries, t);
        const float alpha = -std::expm1(-e.w * stretch_[size_t(a)]);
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
    const glm::vec3 light = v_->perspective ? light_[size_t(a)] : glm::vec3(p_.light);
    // n = -g / |g|, l = -light: n.l = g.light / |g|.
    const float n_dot_l = std::max(0.0f, glm::dot(g, light) / length);
    const float specular = float(sp.specular * std::pow(double(n_dot_l), sp.shininess));
    return glm::vec4(glm::vec3(sample) * float(sp.ambient + sp.diffuse * n_dot_l) + specular * sample.w, sample.w);
  }

  // MIP: the transfer function at each pixel's largest value (SPEC 3).
  void classify_maximum(glm::vec4* out) const {
    for (size_t a = 0; a < maximum_.size(); ++a) {
      if (maximum_[a] == -std::numeric_limits<float>::infinity()) continue;
      const glm::vec4 e = table_lookup(p_.table->entries, maximum_[a] * scale_ + offset_);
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
};

// Catmull-Rom weights for the four taps around a point at fraction t past the second.
inline void catmull_rom(float t, float w[4]) {
  const float t2 = t * t, t3 = t2 * t;
  w[0] = 0.5f * (-t3 + 2 * t2 - t);
  w[1] = 0.5f * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5f * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5f * (t3 - t2);
}

}  // namespace

Image composite_intermediate(const CompositeParams& params, int64_t& samples) {
  const ShearWarpView& view = *params.view;
  Image image(view.width, view.height);
  std::vector<int64_t> counts(size_t(view.height), 0);
  visit_voxels(*params.volume, [&](const auto* values) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(values)>>;
    parallel_for(
        0, view.height,
        [&](int64_t b) {
          // One compositor per scanline keeps the threads' scratch apart.
          ScanlineCompositor<T> compositor(params, values);
          counts[size_t(b)] = compositor.scanline(int(b), &image.at(0, int(b)));
        },
        params.threads);
  });
  samples = 0;
  for (int64_t c : counts) samples += c;
  return image;
}

Image warp_intermediate(const Image& intermediate, const ShearWarpView& view, const Camera& local_camera,
                        int threads) {
  Image image(local_camera.width, local_camera.height);
  // An orthographic warp is affine: source = s0 + x sx + y sy.
  auto source_at = [&](double x, double y, glm::dvec2& source) {
    return warp_source(view, camera_ray(local_camera, x, y), source);
  };
  glm::dvec2 s0(0.0), sx(0.0), sy(0.0);
  const bool affine = !view.perspective && source_at(0.5, 0.5, s0) && source_at(1.5, 0.5, sx) && source_at(0.5, 1.5, sy);
  sx -= s0;
  sy -= s0;
  // Each intermediate row's span of non-empty pixels: a final pixel whose
  // 4 x 4 taps miss every span is empty and is not filtered.
  const int iw = intermediate.width, ih = intermediate.height;
  std::vector<glm::ivec2> spans(size_t(ih), glm::ivec2(iw, -1));
  parallel_for(
      0, ih,
      [&](int64_t b) {
        glm::ivec2& span = spans[size_t(b)];
        for (int a = 0; a < iw; ++a)
          if (intermediate.at(a, int(b)) != glm::vec4(0.0f)) {
            span.x = std::min(span.x, a);
            span.y = a;
          }
      },
      threads);
  auto empty_taps = [&](int ia, int ib) {
    for (int b = std::max(ib - 1, 0); b <= std::min(ib + 2, ih - 1); ++b)
      if (spans[size_t(b)].x <= ia + 2 && spans[size_t(b)].y >= ia - 1) return false;
    return true;
  };
  parallel_for(
      0, local_camera.height,
      [&](int64_t y) {
        for (int x = 0; x < local_camera.width; ++x) {
          glm::dvec2 source = s0 + double(x) * sx + double(y) * sy;
          if (!affine && !source_at(x + 0.5, double(y) + 0.5, source)) continue;
          if (!(source.x > -2 && source.y > -2 && source.x < iw + 1 && source.y < ih + 1)) continue;
          const int ia = int(std::floor(source.x)), ib = int(std::floor(source.y));
          if (empty_taps(ia, ib)) continue;
          float wa[4], wb[4];
          catmull_rom(float(source.x - ia), wa);
          catmull_rom(float(source.y - ib), wb);
          glm::vec4 sum(0.0f);
          for (int j = 0; j < 4; ++j) {
            const int b = ib - 1 + j;
            if (b < 0 || b >= intermediate.height) continue;
            glm::vec4 row(0.0f);
            for (int i = 0; i < 4; ++i) {
              const int a = ia - 1 + i;
              if (a >= 0 && a < intermediate.width) row += wa[i] * intermediate.at(a, b);
            }
            sum += wb[j] * row;
          }
          sum = glm::max(sum, glm::vec4(0.0f));
          sum.w = std::min(sum.w, 1.0f);
          image.at(x, int(y)) = sum;
        }
      },
      threads);
  return image;
}

}  // namespace lamina
