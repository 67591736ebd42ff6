// The embedded shader library by file (see library.h).
#include "library.h"

#include <cctype>
#include <map>
#include <stdexcept>

#include "embedded_shaders.h"
#include "oss/model_info.h"

namespace oss::glsl {
namespace {

bool identifier_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The source without its // and /* */ comments.
std::string code_of(std::string_view src) {
  std::string out;
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (src.compare(i, 2, "//") == 0) {
      while (i < src.size() && src[i] != '\n') ++i;
    } else if (src.compare(i, 2, "/*") == 0) {
      const std::size_t end = src.find("*/", i + 2);
      i = end == std::string_view::npos ? src.size() : end + 1;
      out += ' ';
      continue;
    }
    if (i < src.size()) out += src[i];
  }
  return out;
}

// The code of a library file, stripped once per process (the generator asks
// for every table row of every shader it writes).
const std::string& code_of_file(std::string_view file) {
  static const std::map<std::string_view, std::string> kCode = [] {
    std::map<std::string_view, std::string> code;
    for (const auto& s : embedded_shaders()) code.emplace(s.file, code_of(s.source));
    return code;
  }();
  const auto it = kCode.find(file);
  if (it == kCode.end()) throw std::logic_error("embedded shader missing: " + std::string(file));
  return it->second;
}

}  // namespace

std::string_view library_file(std::string_view file) {
  for (const auto& s : embedded_shaders())
    if (s.file == file) return s.source;
  throw std::logic_error("embedded shader missing: " + std::string(file));
}

std::string model_file(Model m, std::string_view file) {
  std::string src(library_file(file));
  if (file != "node_lit_loop.glsl") return src;
  const std::string placeholder = "node_oss_MODEL_", name = "node_oss_" + std::string(model_name(m)) + "_";
  for (std::size_t at = src.find(placeholder); at != std::string::npos; at = src.find(placeholder, at + name.size()))
    src.replace(at, placeholder.size(), name);
  return src;
}

std::vector<std::string_view> library_files(Model m, Lighting l) {
  return model_info(m).glsl_files(l);  // the registry's snippets (oss/model_info.h)
}

const std::string& library_code(std::string_view file) { return code_of_file(file); }

bool shared_file(std::string_view file) {
  return file == "common.glsl" || file == "light.glsl" || file == "scene_light.glsl";
}

bool library_reads(Model m, Lighting l, std::string_view identifier) {
  for (std::string_view file : library_files(m, l)) {
    const std::string& code = code_of_file(file);
    for (std::size_t at = code.find(identifier); at != std::string::npos; at = code.find(identifier, at + 1)) {
      const std::size_t end = at + identifier.size();
      if ((at == 0 || !identifier_char(code[at - 1])) && (end == code.size() || !identifier_char(code[end])))
        return true;
    }
  }
  return false;
}

}  // namespace oss::glsl
