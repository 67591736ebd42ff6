// Measured material presets.
#pragma once

#include <string_view>
#include <vector>

#include "oss/params.h"

namespace oss {

struct Preset {
  std::string_view name;         // lower case, as typed by users: "skin1"
  std::string_view description;  // with its source
  ParamList values;              // applied on top of the table's defaults
};

// Jensen et al. 2001, Figure 5 (reduced sigma_s' and sigma_a in mm^-1,
// eta = 1.3), the paper's white coated material, and the paper's skin.
const std::vector<Preset>& presets();
// Throws std::invalid_argument listing the known presets.
const Preset& find_preset(std::string_view name);

}  // namespace oss
