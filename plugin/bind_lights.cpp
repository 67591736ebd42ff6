// oss.Light, the lights of the scene-lit mode (oss/lights.h).
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "oss/lights.h"

namespace oss::py_bind {
namespace {

LightType type_from(const py::handle& obj) {
  const std::string name = to_name("type", obj);
  if (const auto t = value_in(kLightTypes, name)) return *t;
  throw py::value_error("light type '" + name + "': expected one of " + names_in(kLightTypes));
}

constexpr const char* kLightDoc =
    "A scene light with Blender's falloff: Light(type='point'|'spot'|'sun', position, "
    "direction (the way it shines), color, power (W; sun: W/m^2), spot_size (rad), "
    "spot_blend, spot_cosine: the cone's mask times its cosine, as Cycles 3.x; False: Cycles "
    "4.0+). Values are not checked here, only their types: problem() says what "
    "is wrong, and radiance_lit() raises or skips such lights.";

}  // namespace

void bind_lights(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<Light> cls(m, "Light", kLightDoc);
  def_init(
      cls,
      [](const Text& type, const Vector& position, const Vector& direction, const Vector& color, const Number& power,
         const Number& spot_size, const Number& spot_blend, const Flag& spot_cosine) {
        Light l;
        l.type = type_from(type);
        l.position = to_vec3("position", position);
        l.direction = to_vec3("direction", direction);
        l.color = to_vec3("color", color);
        l.power = to_real("power", power);
        l.spot_size = to_real("spot_size", spot_size);
        l.spot_blend = to_real("spot_blend", spot_blend);
        l.spot_cosine = to_bool("spot_cosine", spot_cosine);
        return l;
      },
      "type"_a = "point", "position"_a = py::make_tuple(0.0, 0.0, 1.0), "direction"_a = py::make_tuple(0.0, 0.0, -1.0),
      "color"_a = py::make_tuple(1.0, 1.0, 1.0), "power"_a = 1000.0, "spot_size"_a = kPi / 4.0, "spot_blend"_a = 0.15,
      "spot_cosine"_a = true);
  cls.def_property_readonly("type", [](const Light& l) { return std::string(name_in(kLightTypes, l.type)); })
      .def_property_readonly("position", [](const Light& l) { return to_tuple(l.position); })
      .def_property_readonly("direction", [](const Light& l) { return to_tuple(l.direction); })
      .def_property_readonly("color", [](const Light& l) { return to_tuple(l.color); })
      .def_readonly("power", &Light::power)
      .def_readonly("spot_size", &Light::spot_size)
      .def_readonly("spot_blend", &Light::spot_blend)
      .def_readonly("spot_cosine", &Light::spot_cosine);
  def(
      cls, "problem", [](const Light& l, const Text& name) { return light_problem(l, escaped(to_text("name", name))); },
      "name"_a = "light", "Why the light cannot be used ('' when it can); `name` is shown escaped as repr() does.");
  def(
      cls, "sample",
      [](const Light& l, const Vector& P, const Vector& N) {
        const Vec3 p = to_finite_vec3("P", P), n = to_direction("N", N);
        const std::string problem = light_problem(l, "self");
        if (!problem.empty()) throw py::value_error(problem);
        const LightSample s = sample_light(l, p, n);
        py::dict d;
        d["L"] = to_tuple(s.L);
        d["dist"] = s.dist;
        d["E"] = to_tuple(s.E);
        return d;
      },
      "P"_a, "N"_a = py::make_tuple(0.0, 0.0, 1.0),
      "Direction L toward the light, distance, and irradiance E at P (Blender's falloff). P finite, N a "
      "non-zero direction; a light that problem() rejects raises ValueError.");
  def(cls, "__repr__", [](const Light& l) {
    return std::string("oss.Light(type='") + std::string(name_in(kLightTypes, l.type)) +
           "', power=" + fmt_real(l.power) + ")";
  });
}

}  // namespace oss::py_bind
