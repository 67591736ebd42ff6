// The views of a Material each model's formulas take (oss/models.h), and
// the dipole's extinction check.
#include "kernels.h"

namespace oss {

using namespace models_detail;

WardParams ward_params(const Material& m) noexcept { return {m.alpha_x, m.alpha_y, m.rho_s, m.ward_variant}; }

DipoleParams dipole_params(const Material& m) noexcept { return {m.sigma_a, m.sigma_s, m.eta}; }

OssLayer oss_layer(const Material& m) noexcept { return {m.sigma_a, m.sigma_s, m.g, m.d, m.eta_t, m.eta_b}; }

OssShading oss_shading(const Material& m) noexcept { return {m.rho_d, m.rho_ts, m.f_s, m.dL_min, m.L_all}; }

void validate_extinction(const Material& m) { require_extinction(m); }

}  // namespace oss
