// Light validation (see oss/lights.h).
#include "oss/lights.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "oss/format.h"

namespace oss {
namespace {

bool usable(double v) { return usable_amount(v); }

}  // namespace

std::string point_light_problem(const PointLight& light) {
  if (!all_finite(light.position))
    return "light_position = " + fmt(light.position) + ": expected finite coordinates (scene units)";
  for (int c = 0; c < 3; ++c)
    if (!usable(light.color[c]))
      return "light_color = " + fmt(light.color) + ": expected finite values >= 0 in every channel";
  if (!usable(light.L)) return "L (light intensity) = " + fmt(light.L) + ": expected a finite value >= 0";
  return "";
}

std::string light_problem(const Light& light, const std::string& name) {
  const std::string who = "light '" + name + "'";
  for (int c = 0; c < 3; ++c)
    if (!usable(light.color[c])) return who + " has colour " + fmt(light.color) + ": expected finite values >= 0";
  if (!usable(light.power)) return who + " has power " + fmt(light.power) + ": expected a finite value >= 0";
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(light.position[c])) return who + " has a non-finite position";
    if (!std::isfinite(light.direction[c])) return who + " has a non-finite direction";
  }
  if (light.type != LightType::point && !(glm::dot(light.direction, light.direction) > 1e-300))
    return who + " has a zero direction";
  if (light.type == LightType::spot) {
    if (!(light.spot_size > 0.0 && light.spot_size <= kPi))
      return who + " has spot_size " + fmt(light.spot_size) + ": expected 0 < spot_size <= pi (rad)";
    if (!(light.spot_blend >= 0.0 && light.spot_blend <= 1.0))
      return who + " has spot_blend " + fmt(light.spot_blend) + ": expected 0 <= spot_blend <= 1";
  }
  return "";
}

void validate_light(const Light& light, const std::string& name) {
  const std::string problem = light_problem(light, name);
  if (!problem.empty()) throw std::invalid_argument(problem);
}

}  // namespace oss
