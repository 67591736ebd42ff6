// The model registry (oss/model_info.h): each model class's row, in
// ModelTypes' order (the rows themselves: core/src/models/<model>.cpp).
#include "oss/model_info.h"

#include <string>

#include "oss/models.h"

namespace oss {
namespace {

template <class... M>
std::vector<ModelInfo> rows_of(ModelList<M...>) {
  return {M::info()...};
}

}  // namespace

const std::vector<ModelInfo>& model_table() {
  static const std::vector<ModelInfo> table = rows_of(ModelTypes{});
  return table;
}

const ModelInfo& model_info(Model m) noexcept { return model_table()[static_cast<std::size_t>(m)]; }

std::string model_names_text() {
  std::string out;
  for (const ModelInfo& row : model_table()) out += (out.empty() ? "" : ", ") + std::string(row.name);
  return out;
}

}  // namespace oss
