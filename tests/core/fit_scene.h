// The fit's synthetic scene, shared by tests/core/test_fit.cpp and
// bench/fit_bench.cpp: shading points on three spheres seen by three
// cameras, the scene-lit mode's three lights (point key, sun fill, spot
// behind) with random shadows, the exact mode's one point light, and a
// thickness; the target is what render() puts there.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

#include "oss/fit.h"

namespace oss_test {

using oss::FitMode;
using oss::Vec3;

// Shading points on three spheres, each seen by one of three cameras (only
// points facing it), with the lights of the mode, point-major arrays.
struct Scene {
  std::size_t n = 0;
  std::vector<double> P, N, T, V, thickness, visibility, target;
  std::vector<double> E_front, E_back;  // the world's light (with_world); empty: none
  std::vector<oss::Light> lights;
  oss::PointLight key;
  FitMode mode = FitMode::scene;

  Scene(std::size_t count, FitMode m, unsigned seed = 1) : n(count), mode(m) {
    std::mt19937_64 gen(seed);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const Vec3 centres[3] = {{-1.1, 0.0, 0.0}, {0.0, 0.2, 0.1}, {1.0, -0.1, -0.2}};
    const double radii[3] = {0.5, 0.6, 0.4};
    const Vec3 cameras[3] = {{0.0, -4.0, 1.0}, {3.0, -3.0, 2.0}, {-3.0, -2.0, -1.0}};
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t s = i % 3;
      const Vec3 cam = cameras[(i / 3) % 3];
      Vec3 nrm, p, v;
      do {  // a point of sphere s that the camera sees (N.V > 0.05)
        nrm = glm::normalize(Vec3(normal(gen), normal(gen), normal(gen)));
        p = centres[s] + radii[s] * nrm;
        v = glm::normalize(cam - p);
      } while (glm::dot(nrm, v) < 0.05);
      // The tangent along the sphere's parallels, turned by a random angle
      // per sphere so that the anisotropic lobe is seen in many frames.
      const Vec3 axis = glm::normalize(Vec3(0.3 * double(s), 0.2, 1.0));
      Vec3 t = glm::cross(axis, nrm);
      if (glm::dot(t, t) < 1e-8) t = Vec3(1.0, 0.0, 0.0);
      t = glm::normalize(t);
      for (int c = 0; c < 3; ++c) {
        P.push_back(p[c]);
        N.push_back(nrm[c]);
        T.push_back(t[c]);
        V.push_back(v[c]);
      }
      // 0.3 to 4 mm at the default 1000 mm per scene unit.
      thickness.push_back(0.0003 + 0.0037 * uniform(gen));
    }
    if (mode == FitMode::scene) {
      oss::Light key_light;  // key: a point light front right above
      key_light.position = {2.0, -3.0, 3.0};
      key_light.power = 700.0;
      key_light.color = {1.0, 0.95, 0.9};
      oss::Light fill;  // fill: a weak sun from the left
      fill.type = oss::LightType::sun;
      fill.direction = glm::normalize(Vec3(1.0, 0.6, -0.4));
      fill.power = 0.6;
      fill.color = {0.8, 0.9, 1.0};
      oss::Light back;  // back: a spot behind, which the translucent terms show
      back.type = oss::LightType::spot;
      back.position = {0.0, 3.5, 0.5};
      back.direction = glm::normalize(-back.position);
      back.spot_size = 1.6;
      back.power = 1500.0;
      lights = {key_light, fill, back};
      // Shadows: mostly lit, some dark, some soft.
      for (std::size_t i = 0; i < n * lights.size(); ++i) {
        const double u = uniform(gen);
        visibility.push_back(u < 0.8 ? 1.0 : u < 0.9 ? 0.0 : uniform(gen));
      }
    } else {
      key = {{0.8, -1.2, 1.2}, {1.0, 0.95, 0.9}, 2.0};
    }
    target.assign(3 * n, 0.0);
  }

  oss::FitData data() const {
    oss::FitData d;
    const oss::Vec3View p{P.data(), 3, 1}, nn{N.data(), 3, 1}, t{T.data(), 3, 1}, v{V.data(), 3, 1};
    d.points = {n, p, nn, t, v, thickness.data()};
    d.target = target.data();
    d.mode = mode;
    d.lights = {lights.data(), lights.size(), visibility.empty() ? nullptr : visibility.data()};
    d.light = key;
    if (!E_front.empty()) {
      d.E_front = {E_front.data(), 3, 1};
      d.E_back = {E_back.data(), 3, 1};
    }
    return d;
  }

  // A world's light at every point: a sky brighter above (E_front from the
  // hemisphere around N) and a bluish ground bounce (E_back), in W/m^2.
  void with_world() {
    for (std::size_t i = 0; i < n; ++i) {
      const double up = 0.5 + 0.5 * N[3 * i + 2];
      for (double e : {0.3 + 0.2 * up, 0.32 + 0.2 * up, 0.4 + 0.25 * up}) E_front.push_back(e);
      for (double e : {0.05, 0.06, 0.08 + 0.02 * up}) E_back.push_back(e);
    }
  }

  // The target: the core's radiance of a model for a material, times gain.
  template <class ModelT>
  void render(const oss::Material& m, double gain = 1.0) {
    const ModelT model(m);
    oss::FitData d = data();
    const oss::Vec3OutView out{target.data(), 3, 1};
    if (mode == FitMode::exact)
      model.radiance(d.points, key, out);
    else
      model.radiance_lit(d.points, d.lights, out);
    if (d.E_front.data) {
      std::vector<double> world(3 * n);
      model.radiance_ambient(d.points, d.E_front, d.E_back, oss::Vec3OutView{world.data(), 3, 1});
      for (std::size_t k = 0; k < world.size(); ++k) target[k] += world[k];
    }
    for (double& x : target) x *= gain;
  }

  // The share of target values that the display curve clips at white.
  double clipped_fraction() const {
    std::size_t k = 0;
    for (double x : target) k += x >= 1.0;
    return double(k) / double(target.size());
  }
};

}  // namespace oss_test
