// Fitted preset files (see oss/preset_file.h): JSON read and written with
// nlohmann::json (Debian's nlohmann-json3-dev), checked against the
// parameter table, written by the project's one writer (oss/output_files.h).
#include "oss/preset_file.h"

#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "oss/input_file.h"
#include "oss/message_text.h"
#include "oss/model_info.h"
#include "oss/models.h"
#include "oss/output_files.h"
#include "oss/presets.h"

namespace oss {
namespace {

// ordered_json keeps the keys in the file's order: the first unknown key is
// the first one in the file, and "fit" is written back in its own order.
using Json = nlohmann::ordered_json;

constexpr const char* kTopKeys[] = {"format", "version", "name", "model", "mode", "base_preset", "values", "fit"};

// Text that goes into a one-line message: backslashes and control characters
// escaped (\\, \x0a), so that a file name or key cannot split the line.
std::string escaped(std::string_view s) { return escape_controls(s); }

std::string file_label(const std::string& path) { return "preset file '" + escaped(path) + "'"; }

// A JSON value as it is shown in a message: its JSON text, on one line, cut
// at 60 characters.
std::string shown(const Json& v) {
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// "a string", "an array", ... for "got ...".
std::string kind_of(const Json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean (" + shown(v) + ")";
  if (v.is_number()) return "a number (" + shown(v) + ")";
  if (v.is_string()) return "a string (" + shown(v) + ")";
  if (v.is_array()) return "an array (" + shown(v) + ")";
  return "an object";
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

bool model_reads(const ParamInfo& p, Model model) {
  return param_read(p, model, kModeExact) || param_read(p, model, kModeScene);
}

std::string model_param_names(Model model) {
  std::vector<std::string> names;
  for (const ParamInfo* p : preset_file_params(model)) names.emplace_back(p->name);
  return join(names);
}

std::string model_names() {
  std::string out;
  for (const ModelInfo& row : model_table()) out += (out.empty() ? "\"" : ", \"") + std::string(row.name) + "\"";
  return out;
}

// Throws the one-line error of a file: "preset file 'PATH': MESSAGE".
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& msg) const { throw std::invalid_argument(file_label(path_) + ": " + msg); }
  [[noreturn]] void fail_key(const std::string& key, const std::string& msg) const {
    fail("key '" + escaped(key) + "': " + msg);
  }

  // At most kMaxInputFileBytes (oss/input_file.h): a preset file is a few kB.
  std::string read_text() const { return read_input_file(path_, file_label(path_), "a preset file"); }

  // Parses JSON; a repeated key in any object is an error (the parser would
  // keep the last one silently).
  Json parse(const std::string& text) const {
    struct Frame {
      bool object;
      std::set<std::string> keys;
      std::string key;  // the object's current key
    };
    std::vector<Frame> stack;
    auto callback = [&](int, Json::parse_event_t event, Json& parsed) {
      using E = Json::parse_event_t;
      switch (event) {
        case E::object_start:
          stack.push_back({true, {}, {}});
          break;
        case E::array_start:
          stack.push_back({false, {}, {}});
          break;
        case E::object_end:
        case E::array_end:
          if (!stack.empty()) stack.pop_back();
          break;
        case E::key: {
          Frame& top = stack.back();
          top.key = parsed.get<std::string>();
          if (!top.keys.insert(top.key).second) {
            std::string where;
            for (const Frame& f : stack)
              if (f.object) where += (where.empty() ? "" : ".") + f.key;
            fail_key(where, "appears twice in the same object: expected each key once");
          }
          break;
        }
        case E::value:
          break;
      }
      return true;
    };
    try {
      return Json::parse(text, callback);
    } catch (const Json::exception& e) {
      // "[json.exception.parse_error.101] parse error at line 3, column 1: ..."
      std::string what = e.what();
      const auto bracket = what.find("] ");
      if (what.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
      fail("is not valid JSON: " + escaped(what));
    }
  }

  const Json& require(const Json& doc, const char* key, const std::string& expected) const {
    const auto it = doc.find(key);
    if (it == doc.end()) fail("key '" + std::string(key) + "' is missing: expected " + expected);
    return *it;
  }

  std::string require_string(const Json& doc, const char* key, const std::string& expected) const {
    const Json& v = require(doc, key, expected);
    if (!v.is_string()) fail_key(key, "expected " + expected + ", got " + kind_of(v));
    return v.get<std::string>();
  }

  // One entry of "values", in the type its table row asks for, checked by
  // set_param on a scratch material.
  ParamValue value_of(const ParamInfo& p, const Json& v) const {
    const std::string key = "values." + std::string(p.name);
    ParamValue out;
    switch (p.type) {
      case ParamType::Float:
        if (!v.is_number()) fail_key(key, "expected a number, got " + kind_of(v));
        out = v.get<double>();
        break;
      case ParamType::Color: {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
          fail_key(key, "expected a colour [r, g, b] of three numbers, got " + kind_of(v));
        out = Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
        break;
      }
      case ParamType::Enum: {
        std::vector<std::string> choices;
        for (auto c : param_choices(p)) choices.push_back("\"" + std::string(c) + "\"");
        if (!v.is_string()) fail_key(key, "expected one of " + join(choices) + " (a string), got " + kind_of(v));
        out = escaped(v.get<std::string>());  // a control character is no choice: set_param refuses it
        break;
      }
      case ParamType::Bool:
        if (!v.is_boolean()) fail_key(key, "expected true or false, got " + kind_of(v));
        out = v.get<bool>() ? 1.0 : 0.0;
        break;
    }
    try {
      Material scratch = make_material();
      set_param(scratch, p.name, out);
    } catch (const std::invalid_argument& e) {
      fail_key(key, e.what());
    }
    return out;
  }

  PresetFile read() const {
    const std::string text = read_text();
    // A UTF-16 file (Windows' Notepad "Unicode") begins with its byte-order mark.
    if (text.rfind("\xff\xfe", 0) == 0 || text.rfind("\xfe\xff", 0) == 0)
      fail("is UTF-16 text (it begins with a UTF-16 byte-order mark): expected JSON in UTF-8");
    const Json doc = parse(text);
    if (!doc.is_object()) fail("expected a JSON object (an OSS preset file) at the top level, got " + kind_of(doc));

    const std::string format_expected = "\"" + std::string(kPresetFileFormat) + "\"";
    const Json& format = require(doc, "format", format_expected + " (an OSS preset file)");
    if (!format.is_string() || format.get<std::string>() != kPresetFileFormat)
      fail_key("format", "expected " + format_expected + " (an OSS preset file), got " + kind_of(format));
    const std::string version_expected = std::to_string(kPresetFileVersion) + " (this build reads version " +
                                         std::to_string(kPresetFileVersion) + " of the format)";
    const Json& version = require(doc, "version", version_expected);
    if (!version.is_number_integer() || version.get<long long>() != kPresetFileVersion)
      fail_key("version", "expected " + version_expected + ", got " + kind_of(version));

    std::vector<std::string> top;
    for (const char* k : kTopKeys) top.emplace_back(k);
    for (const auto& item : doc.items()) {
      bool known = false;
      for (const char* k : kTopKeys) known = known || item.key() == k;
      if (!known) fail("unknown key '" + escaped(item.key()) + "': expected one of " + join(top));
    }

    PresetFile out;
    out.name = require_string(doc, "name", "the preset's name (a string)");
    const std::string model = require_string(doc, "model", "one of " + model_names());
    try {
      out.model = model_from_name(escaped(model));
    } catch (const std::invalid_argument& e) {
      fail_key("model", e.what());
    }
    out.mode = require_string(doc, "mode", "\"scene\" or \"exact\"");
    if (out.mode != "scene" && out.mode != "exact")
      fail_key("mode", "expected \"scene\" or \"exact\", got " + kind_of(doc["mode"]));
    if (doc.contains("base_preset")) {
      const Json& base = doc["base_preset"];
      if (!base.is_string()) fail_key("base_preset", "expected the name of a built-in preset, got " + kind_of(base));
      try {
        out.base_preset = find_preset(escaped(base.get<std::string>())).name;
      } catch (const std::invalid_argument& e) {
        fail_key("base_preset", e.what());
      }
    }

    const Json& values = require(doc, "values", "an object of parameter values");
    if (!values.is_object()) fail_key("values", "expected an object of parameter values, got " + kind_of(values));
    ParamList list;
    for (const auto& item : values.items()) {
      const std::string& name = item.key();
      const ParamInfo* row = nullptr;
      for (const auto& p : param_table())
        if (p.name == name) row = &p;
      if (row == nullptr)
        fail("unknown key 'values." + escaped(name) + "': expected a parameter of model '" +
             std::string(model_name(out.model)) + "': " + model_param_names(out.model));
      bool in_file = false;
      for (const ParamInfo* p : preset_file_params(out.model)) in_file = in_file || p == row;
      if (!in_file)
        fail_key("values." + name, "parameter '" + name + "' is not read by model '" +
                                       std::string(model_name(out.model)) +
                                       "': expected one of its parameters: " + model_param_names(out.model));
      list.emplace_back(name, value_of(*row, item.value()));
    }
    try {
      out.material = make_material(out.base_preset, list);
    } catch (const std::invalid_argument& e) {
      fail_key("values", e.what());
    }
    // The model's own checks (the dipole's extinction floor, which no single
    // row can see).
    try {
      visit_model(out.model, out.material, [](const auto&) {});
    } catch (const std::invalid_argument& e) {
      fail_key("values", e.what());
    }

    if (doc.contains("fit")) {
      const Json& fit = doc["fit"];
      if (!fit.is_object())
        fail_key("fit", "expected an object (the fit's reference, errors, free parameters, ...), got " + kind_of(fit));
      out.fit_json = fit.dump();
    }
    return out;
  }

 private:
  std::string path_;
};

Json value_json(const ParamInfo& p, const Material& m) {
  const ParamValue v = get_param(m, p.name);
  switch (p.type) {
    case ParamType::Color: {
      const Vec3 c = std::get<Vec3>(v);
      return Json::array({c.x, c.y, c.z});  // written as [r, g, b] on one line (value_text)
    }
    case ParamType::Enum:
      return std::get<std::string>(v);
    case ParamType::Bool:
      return std::get<double>(v) != 0.0;
    case ParamType::Float:
      break;
  }
  return std::get<double>(v);
}

// One value's JSON text: a colour as "[r, g, b]".
std::string value_text(const Json& v) {
  if (!v.is_array()) return v.dump();
  return "[" + v[0].dump() + ", " + v[1].dump() + ", " + v[2].dump() + "]";
}

// Indents every line after the first of a JSON text by two spaces (a JSON
// string holds no raw newline, so every newline is between tokens).
std::string indented(const std::string& text) {
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '\n') out += "  ";
  }
  return out;
}

[[noreturn]] void write_error(const std::string& path, const std::string& what, int err) {
  throw std::runtime_error(file_label(path) + ": cannot be written (" + what + "): " + std::strerror(err));
}

}  // namespace

std::vector<const ParamInfo*> preset_file_params(Model model) {
  std::vector<const ParamInfo*> out;
  for (const auto& p : param_table()) {
    bool wanted = model_reads(p, model);
    for (const auto& q : param_table()) wanted = wanted || (q.follows == p.name && model_reads(q, model));
    if (wanted) out.push_back(&p);
  }
  return out;
}

PresetFile read_preset_file(const std::string& path) { return Reader(path).read(); }

std::string preset_file_text(const PresetFile& preset) {
  auto fail = [](const std::string& msg) { throw std::invalid_argument(msg); };
  if (preset.mode != "scene" && preset.mode != "exact")
    fail("mode '" + escaped(preset.mode) + "': expected \"scene\" or \"exact\"");
  if (!preset.base_preset.empty()) find_preset(preset.base_preset);  // throws, naming the known presets
  validate(preset.material);
  visit_model(preset.model, preset.material, [](const auto&) {});  // the model's own checks
  Json fit;
  if (!preset.fit_json.empty()) {
    try {
      fit = Json::parse(preset.fit_json);
    } catch (const Json::exception& e) {
      fail(std::string("fit is not valid JSON: ") + escaped(e.what()));
    }
    if (!fit.is_object()) fail("fit: expected a JSON object, got " + kind_of(fit));
  }
  auto line = [](const char* key, const Json& v) { return "  \"" + std::string(key) + "\": " + v.dump() + ",\n"; };
  std::string text = "{\n";
  text += line("format", std::string(kPresetFileFormat));
  text += line("version", kPresetFileVersion);
  try {
    text += line("name", preset.name);
  } catch (const Json::exception&) {
    fail("name '" + escaped(preset.name) + "': expected text in UTF-8");
  }
  text += line("model", std::string(model_name(preset.model)));
  text += line("mode", preset.mode);
  if (!preset.base_preset.empty()) text += line("base_preset", preset.base_preset);
  text += "  \"values\": {\n";
  const auto params = preset_file_params(preset.model);
  for (std::size_t i = 0; i < params.size(); ++i)
    text += "    \"" + std::string(params[i]->name) + "\": " + value_text(value_json(*params[i], preset.material)) +
            (i + 1 < params.size() ? ",\n" : "\n");
  text += "  }";
  if (!preset.fit_json.empty()) text += ",\n  \"fit\": " + indented(fit.dump(2));
  text += "\n}\n";
  return text;
}

void write_preset_file(const std::string& path, const PresetFile& preset) {
  std::string text;
  try {
    text = preset_file_text(preset);  // every check before the file system is touched
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file_label(path) + ": " + e.what());
  }
  const auto slash = path.find_last_of('/');
  if (path.empty() || slash + 1 == path.size())
    throw std::invalid_argument(file_label(path) + ": expected the path of a file, not a folder");
  // oss/output_files.h: a regular file replaced atomically, a symlink written
  // through, a device or FIFO written into, a socket or block device refused.
  try {
    write_file_atomic(path, text);
  } catch (const OutputError& e) {
    if (e.err == 0)
      throw std::runtime_error(file_label(path) + ": cannot be written: " + escaped(e.step) +
                               ": expected a regular file, a character device or a FIFO");
    write_error(path, escaped(e.step), e.err);
  }
}

}  // namespace oss
