// Identifiers and comments made from user input (material names).
#include <cctype>

#include "oss/glsl.h"

namespace oss::glsl {

std::string sanitize_identifier(std::string_view name) {
  std::string id;
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    const bool ok = u < 128 && (std::isalnum(u) || c == '_');
    const char out = ok ? c : '_';
    // "__" anywhere in an identifier is reserved in GLSL.
    if (out == '_' && (id.empty() || id.back() == '_')) continue;
    id += out;
    if (id.size() >= 48) break;
  }
  while (!id.empty() && id.back() == '_') id.pop_back();
  if (id.empty()) return "material";
  if (std::isdigit(static_cast<unsigned char>(id[0]))) id = "m" + id;
  return id.size() > 48 ? id.substr(0, 48) : id;
}

std::string sanitize_comment(std::string_view text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    // Printable ASCII only: no newline (it would end the comment), no
    // backslash (a line continuation in the preprocessor).
    out += (u >= 32 && u < 127 && c != '\\') ? c : '?';
    if (out.size() >= 120) break;
  }
  return out;
}

std::string input_identifier(std::string_view material_id, std::string_view name) {
  std::string id = "oss_";
  if (!material_id.empty()) id += std::string(material_id) + "_";
  return id + std::string(name);
}

}  // namespace oss::glsl
