// Numbers as the core's messages show them: the shortest of %.6g .. %.17g
// that reads back as the same double, so that usual values stay short and a
// refused value shows enough digits to be seen out of range (1.0000001, not
// "1"). One definition for the parameter table, the lights and the fit.
#pragma once

#include <string>

#include "oss/common.h"

namespace oss {

std::string fmt(double v);
std::string fmt(const Vec3& v);  // "(x, y, z)"

}  // namespace oss
