// oss-glsl --library FILE (see library_file.h).
#include "library_file.h"

#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "oss/input_file.h"
#include "oss/message_text.h"
#include "oss/preset_file.h"
#include "oss/presets.h"

namespace oss::glsl {
namespace {

// The words of a line; "..." keeps spaces.
std::vector<std::string> split(const std::string& line, const std::string& where) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    std::string word;
    if (line[i] == '"') {
      const std::size_t end = line.find('"', i + 1);
      if (end == std::string::npos) throw std::invalid_argument(where + ": unterminated \"");
      word = line.substr(i + 1, end - i - 1);
      i = end + 1;
    } else {
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') word += line[i++];
    }
    out.push_back(word);
  }
  return out;
}

}  // namespace

ParamValue parse_param_value(const std::string& text, const std::string& where) {
  auto number = [](const std::string& s, double* out) {
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size();
  };
  if (text.find(',') != std::string::npos) {
    // Exactly three numbers: "1,2,3," and "1,,3" are no colour.
    const std::size_t a = text.find(','), b = text.find(',', a + 1);
    Vec3 v;
    if (b == std::string::npos || text.find(',', b + 1) != std::string::npos || !number(text.substr(0, a), &v.x) ||
        !number(text.substr(a + 1, b - a - 1), &v.y) || !number(text.substr(b + 1), &v.z))
      throw std::invalid_argument(where + ": expected r,g,b (three numbers)");
    return v;
  }
  double x;
  if (number(text, &x)) return x;
  return text;
}

std::vector<Options> read_library_file(const std::string& path, const Options& shared) {
  // At most kMaxInputFileBytes, as a preset file: a list of materials is a few kB.
  std::istringstream in(
      read_input_file(path, "--library '" + escape_controls(path) + "'", "a list of materials (one per line)"));
  std::vector<Options> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = path + ":" + std::to_string(number);
    const std::vector<std::string> w = split(line, where);
    if (w.empty() || w[0][0] == '#') continue;
    Options o = shared;
    std::string preset, preset_file;
    bool model_given = false;
    ParamList params;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::string& a = w[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= w.size()) throw std::invalid_argument(where + ": " + a + " needs a value");
        if (w[i + 1].empty() && a != "--name")  // "" is no model, preset or file ("--name" "": unnamed)
          throw std::invalid_argument(where + ": " + a + " '': expected a value");
        return w[++i];
      };
      try {
        if (a == "--name")
          o.name = value();
        else if (a == "--model") {
          o.model = model_from_name(value());
          model_given = true;
        } else if (a == "--preset")
          preset = value();
        else if (a == "--preset-file")
          preset_file = value();
        else if (a == "--param") {
          const std::string kv = value();
          const auto eq = kv.find('=');
          if (eq == std::string::npos || eq == 0)
            throw std::invalid_argument("--param " + kv + ": expected NAME=VALUE");
          params.emplace_back(kv.substr(0, eq), parse_param_value(kv.substr(eq + 1), "--param " + kv));
        } else if (a == "--uniforms")
          o.uniforms = true;
        else if (a == "--isotropic")
          o.isotropic = true;
        else
          throw std::invalid_argument("'" + a +
                                      "' is not a material option (--name, --model, --preset, "
                                      "--preset-file, --param, --uniforms, --isotropic); the library's "
                                      "target, precision, lights and thickness go on the command line");
      } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        throw std::invalid_argument(msg.compare(0, where.size(), where) == 0 ? msg : where + ": " + msg);
      }
    }
    try {
      if (preset_file.empty()) {
        o.material = make_material(preset, params);
      } else {
        if (!preset.empty()) throw std::invalid_argument("--preset and --preset-file both give the material: use one");
        const PresetFile file = read_preset_file(preset_file);
        if (model_given && o.model != file.model)
          throw std::invalid_argument("--model " + std::string(model_name(o.model)) +
                                      " disagrees with the preset file's model '" +
                                      std::string(model_name(file.model)) + "'");
        o.model = file.model;
        o.material = file.material;
        for (const auto& [name, v] : params) set_param(o.material, name, v);
      }
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
    out.push_back(std::move(o));
  }
  if (out.empty()) throw std::invalid_argument("--library '" + path + "': no materials (one per line)");
  return out;
}

}  // namespace oss::glsl
