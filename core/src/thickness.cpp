// The thickness bake: Embree 3 ray casting over a cone around -n (see
// oss/thickness.h for the definition and its citations).
#include "oss/thickness.h"

#if OSS_EMBREE_MAJOR >= 4
#include <embree4/rtcore.h>
#else
#include <embree3/rtcore.h>
#endif

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "oss/common.h"

namespace oss {
namespace {

constexpr double kInvGolden = 0.61803398874989484820;  // 1 / golden ratio: the Fibonacci lattice's step

// The origin's offset into the body, relative to the bounding-box diagonal.
// 1e-5: about 300 float ulps of the centred coordinates (rounding ~6e-8 of
// the half diagonal), so a ray does not start on the triangles that meet at
// the origin, where a hit at t = 0 is decided by rounding; and far below any
// thickness worth measuring (0.02 mm on a 2 m character).
constexpr double kOffset = 1e-5;

// The shortest of %.6g (as the parameter table's messages) and %.17g that
// reads back as v, so a message shows the value that was refused.
std::string str(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  if (std::isfinite(v) && std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string str(const glm::dvec3& v) { return "(" + str(v.x) + ", " + str(v.y) + ", " + str(v.z) + ")"; }

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// SplitMix64 (Steele, Lea & Flood 2014): a well-mixed 64-bit hash of a counter.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The top 53 bits as a double in [0, 1).
double unit(std::uint64_t x) { return static_cast<double>(x >> 11) * 0x1.0p-53; }

// An orthonormal basis (b1, b2) around the unit vector a: Duff et al. 2017,
// "Building an Orthonormal Basis, Revisited", JCGT 6(1), Listing 3 (no
// singularity at a.z = -1, unlike Frisvad 2012).
void basis(const glm::dvec3& a, glm::dvec3& b1, glm::dvec3& b2) {
  const double sign = std::copysign(1.0, a.z);
  const double A = -1.0 / (sign + a.z);
  const double B = a.x * a.y * A;
  b1 = {1.0 + sign * a.x * a.x * A, sign * B, -sign * a.x};
  b2 = {B, sign + a.y * a.y * A, -a.y};
}

struct EmbreeError {
  std::mutex mutex;
  std::string message;  // the first error, empty if none
};

void on_embree_error(void* user, RTCError code, const char* str_) {
  auto* e = static_cast<EmbreeError*>(user);
  std::lock_guard<std::mutex> lock(e->mutex);
  if (e->message.empty())
    e->message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (str_ ? str_ : "");
}

struct DeviceDeleter {
  void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct SceneDeleter {
  void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
using Device = std::unique_ptr<std::remove_pointer_t<RTCDevice>, DeviceDeleter>;
using Scene = std::unique_ptr<std::remove_pointer_t<RTCScene>, SceneDeleter>;

// Embree's intersection filter: rejects hits where the ray enters a surface
// (dot(d, Ng) <= 0 with our counter-clockwise Ng, computed here rather than
// taken from Embree so the winding convention is ours), so traversal goes on
// to the nearest hit where the ray exits the body.
void exit_only_filter(const RTCFilterFunctionNArguments* args) {
  const auto* normals = static_cast<const std::vector<glm::vec3>*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const glm::vec3& ng = (*normals)[RTCHitN_primID(args->hit, args->N, i)];
    const float d = RTCRayN_dir_x(args->ray, args->N, i) * ng.x + RTCRayN_dir_y(args->ray, args->N, i) * ng.y +
                    RTCRayN_dir_z(args->ray, args->N, i) * ng.z;
    if (!(d > 0.0f)) args->valid[i] = 0;
  }
}

}  // namespace

void validate(const ThicknessOptions& o) {
  if (!(o.cone_angle >= 0.0 && o.cone_angle <= kThicknessMaxConeAngle))
    throw std::invalid_argument("cone_angle = " + str(o.cone_angle) +
                                " is out of range: expected 0 <= cone_angle <= 89 (degrees, the cone's half angle)");
  if (o.rays < 1 || o.rays > kThicknessMaxRays)
    throw std::invalid_argument("rays = " + std::to_string(o.rays) +
                                " is out of range: expected 1 <= rays <= " + std::to_string(kThicknessMaxRays));
  if (!(o.max_distance >= 0.0 && std::isfinite(o.max_distance)))
    throw std::invalid_argument("max_distance = " + str(o.max_distance) +
                                " is out of range: expected a finite max_distance >= 0 (0: the bounding-box diagonal)");
  if (o.threads < 0)
    throw std::invalid_argument("threads = " + std::to_string(o.threads) +
                                " is out of range: expected threads >= 0 (0: one per core)");
}

std::vector<double> bake_thickness(const std::vector<glm::dvec3>& vertices,
                                   const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                   const std::vector<glm::dvec3>& origins, const std::vector<glm::dvec3>& normals,
                                   const ThicknessOptions& options) {
  validate(options);
  if (triangles.empty())
    throw std::invalid_argument("mesh has no triangles: expected at least one triangle in 'triangles' (" +
                                std::to_string(vertices.size()) + " vertices given)");
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (triangles[t][static_cast<std::size_t>(k)] >= vertices.size())
        throw std::invalid_argument("triangles[" + std::to_string(t) + "][" + std::to_string(k) +
                                    "] = " + std::to_string(triangles[t][static_cast<std::size_t>(k)]) +
                                    " is out of range: expected an index < " + std::to_string(vertices.size()) +
                                    " (the number of vertices)");
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!finite(vertices[i]))
      throw std::invalid_argument("vertices[" + std::to_string(i) + "] = " + str(vertices[i]) +
                                  " is not finite: expected finite coordinates (no NaN or Inf)");
    lo = glm::min(lo, vertices[i]);
    hi = glm::max(hi, vertices[i]);
  }
  if (origins.size() != normals.size())
    throw std::invalid_argument("origins and normals differ in size: " + std::to_string(origins.size()) + " origins, " +
                                std::to_string(normals.size()) + " normals (expected one normal per origin)");
  std::vector<glm::dvec3> axes(origins.size());  // -n, unit
  for (std::size_t i = 0; i < origins.size(); ++i) {
    if (!finite(origins[i]))
      throw std::invalid_argument("origins[" + std::to_string(i) + "] = " + str(origins[i]) +
                                  " is not finite: expected finite coordinates (no NaN or Inf)");
    const double len = finite(normals[i]) ? glm::length(normals[i]) : 0.0;
    // 1e-300: below it the normal has no usable direction (1/len overflows).
    if (!(len > 1e-300) || !std::isfinite(len))
      throw std::invalid_argument("normals[" + std::to_string(i) + "] = " + str(normals[i]) +
                                  " is zero or not finite: expected a non-zero outward normal");
    axes[i] = -normals[i] / len;
  }
  const double diagonal = glm::length(hi - lo);
  // 1e30: the centred coordinates must stay finite in single precision (FLT_MAX ~ 3.4e38) with room to spare.
  if (!(diagonal > 0.0) || !(diagonal < 1e30))
    throw std::invalid_argument("vertices span " + str(diagonal) +
                                ": expected a mesh of non-zero extent (not every vertex at one point) below 1e30");
  std::vector<double> result(origins.size());
  if (origins.empty()) return result;

  const double max_distance = options.max_distance > 0.0 ? options.max_distance : diagonal;
  const double eps = kOffset * diagonal;
  // Single precision for Embree, centred on the bounding box so the float
  // rounding is relative to the mesh's size, not to its distance from 0.
  const glm::dvec3 centre = 0.5 * (lo + hi);

  EmbreeError error;
  Device device(rtcNewDevice(nullptr));
  if (!device)
    throw std::runtime_error("Embree: rtcNewDevice failed (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device.get(), on_embree_error, &error);
  Scene scene(rtcNewScene(device.get()));
  // ROBUST: no traversal shortcuts that lose accuracy, so rays through shared
  // edges and vertices do not slip between triangles.
  rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_ROBUST);

  std::vector<glm::vec3> face_normals(triangles.size());
  RTCGeometry geom = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), triangles.size()));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("Embree: cannot allocate the mesh buffers: " + error.message);
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const glm::dvec3 v = vertices[i] - centre;
    vb[3 * i] = static_cast<float>(v.x);
    vb[3 * i + 1] = static_cast<float>(v.y);
    vb[3 * i + 2] = static_cast<float>(v.z);
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (std::size_t k = 0; k < 3; ++k) ib[3 * t + k] = tri[k];
    const glm::dvec3 ng = glm::cross(vertices[tri[1]] - vertices[tri[0]], vertices[tri[2]] - vertices[tri[0]]);
    face_normals[t] = glm::vec3(ng);  // only its sign against d is used; no need to normalise
  }
  rtcSetGeometryUserData(geom, &face_normals);
  rtcSetGeometryIntersectFilterFunction(geom, exit_only_filter);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene.get(), geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene.get());
  if (!error.message.empty()) throw std::runtime_error("Embree: " + error.message);

  const double a = options.cone_angle * kPi / 180.0;
  const double one_minus_cos = 2.0 * std::sin(0.5 * a) * std::sin(0.5 * a);  // 1 - cos a without cancellation
  const int n_rays = options.rays;

  auto bake_one = [&](std::size_t i) {
    const glm::dvec3& p = origins[i];
    const glm::dvec3& axis = axes[i];
    glm::dvec3 b1, b2;
    basis(axis, b1, b2);
    const std::uint64_t h = splitmix64(options.seed ^ splitmix64(static_cast<std::uint64_t>(i)));
    const double s1 = unit(h), s2 = unit(splitmix64(h));  // the Cranley-Patterson shift of this origin
    const glm::dvec3 o = p + eps * axis;                  // p - eps * n
    const glm::dvec3 of = o - centre;
    double sum = 0.0;
    int hits = 0;
    for (int k = 0; k < n_rays; ++k) {
      const double u = (k + s1) / n_rays;
      const double cos_t = 1.0 - u * one_minus_cos;
      const double sin_t = std::sqrt(std::max(0.0, u * one_minus_cos * (1.0 + cos_t)));  // sqrt(1 - cos^2)
      double phase = k * kInvGolden + s2;
      phase -= std::floor(phase);
      const double phi = 2.0 * kPi * phase;
      const glm::dvec3 d = cos_t * axis + sin_t * (std::cos(phi) * b1 + std::sin(phi) * b2);

#if RTC_VERSION_MAJOR < 4
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
#endif
      RTCRayHit rh{};
      rh.ray.org_x = static_cast<float>(of.x);
      rh.ray.org_y = static_cast<float>(of.y);
      rh.ray.org_z = static_cast<float>(of.z);
      rh.ray.dir_x = static_cast<float>(d.x);
      rh.ray.dir_y = static_cast<float>(d.y);
      rh.ray.dir_z = static_cast<float>(d.z);
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = static_cast<float>(max_distance);
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
#if RTC_VERSION_MAJOR >= 4
      rtcIntersect1(scene.get(), &rh);  // Embree 4: no context; geometry filters still run
#else
      rtcIntersect1(scene.get(), &context, &rh);
#endif
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;  // exits nowhere within max_distance: ignored
      const glm::dvec3 x = o + static_cast<double>(rh.ray.tfar) * d;
      sum += std::min(glm::length(x - p), max_distance);
      ++hits;
    }
    result[i] = hits > 0 ? sum / hits : max_distance;
  };

  std::size_t n_threads = options.threads > 0 ? static_cast<std::size_t>(options.threads)
                                              : std::max(1u, std::thread::hardware_concurrency());
  constexpr std::size_t kBlock = 64;  // origins per work item: enough to amortise the atomic, small for balance
  n_threads = std::min(n_threads, (origins.size() + kBlock - 1) / kBlock);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t begin; (begin = next.fetch_add(kBlock)) < origins.size();)
      for (std::size_t i = begin, end = std::min(begin + kBlock, origins.size()); i < end; ++i) bake_one(i);
  };
  if (n_threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(n_threads - 1);
    try {
      for (std::size_t t = 1; t < n_threads; ++t) pool.emplace_back(worker);
    } catch (const std::system_error&) {
      // No more threads to be had: the ones started and this one share the work.
    }
    worker();
    for (auto& th : pool) th.join();
  }
  if (!error.message.empty()) throw std::runtime_error("Embree: " + error.message);
  return result;
}

}  // namespace oss
