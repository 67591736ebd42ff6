// oss/format.h.
#include "oss/format.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace oss {

std::string fmt(double v) {
  char buf[32];
  for (int digits = 6;; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (digits == 17 || !std::isfinite(v) || std::strtod(buf, nullptr) == v) return buf;
  }
}

std::string fmt(const Vec3& v) { return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")"; }

}  // namespace oss
