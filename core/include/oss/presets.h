// Measured material presets.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "oss/params.h"

namespace oss {

struct Preset {
  std::string_view name;    // lower case, as typed by users: "skin1", "skin1-paper"
  std::string description;  // with its source
  ParamList values;         // applied on top of the table's defaults
  // A calibrated preset ("skin1"): the name of its twin with the paper's
  // values ("skin1-paper"); empty for the twin itself.
  std::string_view paper;
  // The calibrated values' record, relative to the repository
  // ("presets/calibrated/skin1_oss.json"); empty for a paper preset.
  std::string_view calibration;
};

// Every measured medium twice. "<name>-paper": Jensen et al. 2001, Figure 5
// (reduced sigma_s' and sigma_a in mm^-1, eta = 1.3), the paper's white
// coated material and the paper's skin, with the table's defaults for the
// rest (Lee et al. 2014, eq. 6: d = 0.5 mm, rho_d = 1). "<name>": the same
// medium with OSS's d and rho_d calibrated to that medium's diffuse
// reflectance by adding-doubling (oss_compare.calibrate, make presets;
// docs/presets.md). d and rho_d are OSS's alone: the BRDF and the BSSRDF
// render a preset and its paper twin the same.
const std::vector<Preset>& presets();
// Throws std::invalid_argument listing the known presets.
const Preset& find_preset(std::string_view name);

}  // namespace oss
