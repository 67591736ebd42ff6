// Measured material presets (see oss/presets.h).
#include "oss/presets.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace oss {
namespace {

// One medium: its calibrated name, its paper twin's name ("<name>-paper"),
// its label and the paper's values.
struct Medium {
  std::string_view name;
  std::string paper;
  std::string label;
  ParamList values;
};

Medium medium(std::string_view name, std::string label, ParamList values) {
  return {name, std::string(name) + "-paper", std::move(label), std::move(values)};
}

// OSS's values calibrated against a medium's adding-doubling reflectance,
// one row per medium (name, d in mm, rho_d, the record's path).
struct Calibration {
  std::string_view name;
  double d;
  double rho_d;
  std::string_view record;
};

// Written by oss_compare.calibrate (make presets) from presets/calibrated/;
// its --check (batch.calibrate) fails when it is not current.
#include "presets_calibrated.inc"

// One row of Jensen et al. 2001, Figure 5: reduced sigma_s' and sigma_a in
// mm^-1, measured at eta = 1.3; title: the figure's name of the medium.
Medium jensen(std::string_view name, std::string_view title, Vec3 sigma_s, Vec3 sigma_a) {
  return medium(name, std::string(title) + " (Jensen et al. 2001, Fig. 5)",
                {{"sigma_s", sigma_s}, {"sigma_a", sigma_a}, {"eta", 1.3}});
}

const Medium kMedia[] = {
    jensen("apple", "Apple", {2.29, 2.39, 1.97}, {0.0030, 0.0034, 0.046}),
    jensen("chicken1", "Chicken1", {0.15, 0.21, 0.38}, {0.015, 0.077, 0.19}),
    jensen("chicken2", "Chicken2", {0.19, 0.25, 0.32}, {0.018, 0.088, 0.20}),
    jensen("cream", "Cream", {7.38, 5.47, 3.15}, {0.0002, 0.0028, 0.0163}),
    jensen("ketchup", "Ketchup", {0.18, 0.07, 0.03}, {0.061, 0.97, 1.45}),
    jensen("marble", "Marble", {2.19, 2.62, 3.00}, {0.0021, 0.0041, 0.0071}),
    jensen("potato", "Potato", {0.68, 0.70, 0.55}, {0.0024, 0.0090, 0.12}),
    jensen("skimmilk", "Skimmilk", {0.70, 1.22, 1.90}, {0.0014, 0.0025, 0.0142}),
    jensen("skin1", "Skin1", {0.74, 0.88, 1.01}, {0.032, 0.17, 0.48}),
    jensen("skin2", "Skin2", {1.09, 1.59, 1.79}, {0.013, 0.070, 0.145}),
    jensen("spectralon", "Spectralon", {11.6, 20.4, 14.9}, {0.0, 0.0, 0.0}),
    jensen("wholemilk", "Wholemilk", {2.55, 3.21, 3.77}, {0.0011, 0.0024, 0.014}),
    medium("white_coated",
           "The paper's white coated material, fitted with Levenberg-Marquardt (Lee et al. 2014, Fig. 1)",
           {{"sigma_s", Vec3(1.94, 1.94, 1.874)}, {"sigma_a", Vec3(0.000905, 0.001083, 0.002038)}, {"eta", 1.0936}}),
    medium("paper_skin",
           "Skin1 optics with the paper's skin coefficients of eq. 6: rho_d = 1, rho_s = 0.2, rho_ts = 0.01 "
           "(Lee et al. 2014, Sec. 3.3)",
           {{"sigma_s", Vec3(0.74, 0.88, 1.01)},
            {"sigma_a", Vec3(0.032, 0.17, 0.48)},
            {"eta", 1.3},
            {"rho_d", 1.0},
            {"rho_s", 0.2},
            {"rho_ts", 0.01}}),
};

const Calibration* calibration_of(std::string_view name) {
  for (const auto& c : kCalibrated)
    if (c.name == name) return &c;
  return nullptr;
}

// The calibrated preset of a medium, then its paper twin. A medium without a
// row in presets_calibrated.inc keeps the paper's values under both names
// (the core's tests require a row for every medium).
std::vector<Preset> build() {
  std::vector<Preset> out;
  for (const auto& m : kMedia) {
    Preset calibrated{m.name, m.label, m.values, m.paper, {}};
    if (const Calibration* c = calibration_of(m.name)) {
      auto& v = calibrated.values;  // paper_skin sets rho_d itself: the calibrated value replaces it
      v.erase(std::remove_if(v.begin(), v.end(), [](const auto& e) { return e.first == "rho_d"; }), v.end());
      v.emplace_back("rho_d", c->rho_d);
      calibrated.values.emplace_back("d", c->d);
      calibrated.description +=
          "; OSS's d and rho_d calibrated to the medium's adding-doubling reflectance (" + std::string(c->record) + ")";
      calibrated.calibration = c->record;
    }
    out.push_back(std::move(calibrated));
    out.push_back({m.paper, m.label + "; the paper's values", m.values, {}, {}});
  }
  return out;
}

const std::vector<Preset> kPresets = build();

}  // namespace

const std::vector<Preset>& presets() { return kPresets; }

const Preset& find_preset(std::string_view name) {
  for (const auto& p : kPresets)
    if (p.name == name) return p;
  std::string known;
  for (const auto& p : kPresets)
    if (!p.paper.empty()) known += (known.empty() ? "" : ", ") + std::string(p.name);
  throw std::invalid_argument("unknown preset '" + std::string(name) + "'; known presets: " + known +
                              " (calibrated), each also as '<name>-paper' with the paper's values");
}

}  // namespace oss
