// Measured material presets (see oss/presets.h).
#include "oss/presets.h"

#include <stdexcept>
#include <string>

namespace oss {
namespace {

// One row of Jensen et al. 2001, Figure 5: reduced sigma_s' and sigma_a in
// mm^-1, measured at eta = 1.3.
Preset jensen(std::string_view name, std::string_view label, Vec3 sigma_s, Vec3 sigma_a) {
  return {name, label, {{"sigma_s", sigma_s}, {"sigma_a", sigma_a}, {"eta", 1.3}}};
}

const std::vector<Preset> kPresets = {
    jensen("apple", "Apple (Jensen et al. 2001, Fig. 5)", {2.29, 2.39, 1.97}, {0.0030, 0.0034, 0.046}),
    jensen("chicken1", "Chicken1 (Jensen et al. 2001, Fig. 5)", {0.15, 0.21, 0.38}, {0.015, 0.077, 0.19}),
    jensen("chicken2", "Chicken2 (Jensen et al. 2001, Fig. 5)", {0.19, 0.25, 0.32}, {0.018, 0.088, 0.20}),
    jensen("cream", "Cream (Jensen et al. 2001, Fig. 5)", {7.38, 5.47, 3.15}, {0.0002, 0.0028, 0.0163}),
    jensen("ketchup", "Ketchup (Jensen et al. 2001, Fig. 5)", {0.18, 0.07, 0.03}, {0.061, 0.97, 1.45}),
    jensen("marble", "Marble (Jensen et al. 2001, Fig. 5)", {2.19, 2.62, 3.00}, {0.0021, 0.0041, 0.0071}),
    jensen("potato", "Potato (Jensen et al. 2001, Fig. 5)", {0.68, 0.70, 0.55}, {0.0024, 0.0090, 0.12}),
    jensen("skimmilk", "Skimmilk (Jensen et al. 2001, Fig. 5)", {0.70, 1.22, 1.90}, {0.0014, 0.0025, 0.0142}),
    jensen("skin1", "Skin1 (Jensen et al. 2001, Fig. 5)", {0.74, 0.88, 1.01}, {0.032, 0.17, 0.48}),
    jensen("skin2", "Skin2 (Jensen et al. 2001, Fig. 5)", {1.09, 1.59, 1.79}, {0.013, 0.070, 0.145}),
    jensen("spectralon", "Spectralon (Jensen et al. 2001, Fig. 5)", {11.6, 20.4, 14.9}, {0.0, 0.0, 0.0}),
    jensen("wholemilk", "Wholemilk (Jensen et al. 2001, Fig. 5)", {2.55, 3.21, 3.77}, {0.0011, 0.0024, 0.014}),
    {"white_coated",
     "The paper's white coated material, fitted with Levenberg-Marquardt (Lee et al. 2014, Fig. 1)",
     {{"sigma_s", Vec3(1.94, 1.94, 1.874)}, {"sigma_a", Vec3(0.000905, 0.001083, 0.002038)}, {"eta", 1.0936}}},
    {"paper_skin",
     "Skin1 optics with the paper's skin coefficients of eq. 6: rho_d = 1, rho_s = 0.2, rho_ts = 0.01 "
     "(Lee et al. 2014, Sec. 3.3)",
     {{"sigma_s", Vec3(0.74, 0.88, 1.01)},
      {"sigma_a", Vec3(0.032, 0.17, 0.48)},
      {"eta", 1.3},
      {"rho_d", 1.0},
      {"rho_s", 0.2},
      {"rho_ts", 0.01}}},
};

}  // namespace

const std::vector<Preset>& presets() { return kPresets; }

const Preset& find_preset(std::string_view name) {
  for (const auto& p : kPresets)
    if (p.name == name) return p;
  std::string known;
  for (const auto& p : kPresets) known += (known.empty() ? "" : ", ") + std::string(p.name);
  throw std::invalid_argument("unknown preset '" + std::string(name) + "'; known presets: " + known);
}

}  // namespace oss
