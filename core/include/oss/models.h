// The three reflectance models as ready-to-evaluate objects: each is built
// from a validated Material (its constructor throws std::invalid_argument),
// precomputes its per-material constants once, and evaluates outgoing radiance
// for one point light without ever throwing or returning NaN/Inf.
#pragma once

#include <cstddef>

#include "oss/dipole.h"
#include "oss/oss.h"
#include "oss/params.h"
#include "oss/ward.h"

namespace oss {

// One shading point. P is in scene units; N, V are unit vectors (normalised
// again here for safety); T is a tangent hint for Ward's anisotropy, made
// orthogonal to N (any vector not parallel to N works).
struct ShadingPoint {
  Vec3 P{0.0}, N{0.0, 0.0, 1.0}, T{1.0, 0.0, 0.0}, V{0.0, 0.0, 1.0};
};

// The key light: a point light at `position` (scene units), colour and
// intensity L (MODELS.md names).
struct PointLight {
  Vec3 position{0.0, 0.0, 1.0};
  Vec3 color{1.0};
  double L = 1.0;
};

// A strided view of n 3-vectors: element i, component c is at
// data[i * point_stride + c * component_stride]. Covers structure-of-arrays
// (point_stride 1, component_stride n) and numpy (n, 3) arrays (3, 1).
struct Vec3View {
  const double* data = nullptr;
  std::ptrdiff_t point_stride = 3;
  std::ptrdiff_t component_stride = 1;
  Vec3 operator[](std::size_t i) const noexcept {
    const double* p = data + static_cast<std::ptrdiff_t>(i) * point_stride;
    return {p[0], p[component_stride], p[2 * component_stride]};
  }
};

struct Vec3OutView {
  double* data = nullptr;
  std::ptrdiff_t point_stride = 3;
  std::ptrdiff_t component_stride = 1;
  void set(std::size_t i, const Vec3& v) const noexcept {
    double* p = data + static_cast<std::ptrdiff_t>(i) * point_stride;
    p[0] = v.x;
    p[component_stride] = v.y;
    p[2 * component_stride] = v.z;
  }
};

// n shading points as structure of arrays.
struct ShadingBatch {
  std::size_t n = 0;
  Vec3View P, N, T, V;
};

// The paper's "BRDF" comparison model (MODELS.md "Model 1"): Ward specular
// plus a Lambert diffuse term of albedo R_d(alpha') * texture_color,
//   radiance = light_color * L * (albedo/pi * NoL + f_ward * NoL).
class BrdfModel {
 public:
  explicit BrdfModel(const Material& m);
  Vec3 radiance(const ShadingPoint& s, const PointLight& light) const noexcept;
  void radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept;

  const Vec3& albedo() const noexcept { return albedo_; }
  const WardParams& ward() const noexcept { return ward_; }

 private:
  WardParams ward_;
  Vec3 albedo_;
};

// The scaled dipole BSSRDF (paper Sec. 3.2, eqs. (2)-(4)). The real-time trick:
// r is the distance from the shaded point to the light, r = k |x - x_light|
// (k in mm per scene unit), instead of an integral over surface points:
//   radiance = light_color * L * S_d(r) = light_color * L / pi * Ft(eta, |NoL|) R_d(r) Ft(eta, NoV).
// Eq. (2) has no cosine factor, so none is applied. Ft at the light side takes
// |NoL|: in the scaled model the light stands in for the entry point, which may
// lie on either side of a thin part (this is what makes the far side glow).
class BssrdfModel {
 public:
  explicit BssrdfModel(const Material& m);
  Vec3 radiance(const ShadingPoint& s, const PointLight& light) const noexcept;
  void radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept;

  const DipoleConstants& constants() const noexcept { return dipole_; }
  double k() const noexcept { return k_; }
  FresnelMode fresnel() const noexcept { return fresnel_; }

 private:
  DipoleConstants dipole_;
  double k_;
  FresnelMode fresnel_;
};

// OSS, paper eqs. (5) and (6). f_d is computed once per material.
class OssModel {
 public:
  explicit OssModel(const Material& m);
  Vec3 radiance(const ShadingPoint& s, const PointLight& light) const noexcept;
  void radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept;

  const Vec3& f_d() const noexcept { return f_d_; }
  const WardParams& ward() const noexcept { return ward_; }
  const OssShading& shading() const noexcept { return shading_; }

 private:
  WardParams ward_;
  OssShading shading_;
  Vec3 f_d_;
};

// The parameter-struct views of a Material used by the models.
WardParams ward_params(const Material& m) noexcept;
DipoleParams dipole_params(const Material& m) noexcept;
OssLayer oss_layer(const Material& m) noexcept;
OssShading oss_shading(const Material& m) noexcept;

}  // namespace oss
