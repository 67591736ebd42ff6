// Fitted preset files: one material of one model in a JSON file, the output
// of the fitter (oss-fit) and an input of oss.Material, the add-on, oss-glsl
// and oss-compare. The format (README "Preset files"):
//
//   {"format": "oss-preset", "version": 1, "name": "skin fitted",
//    "model": "oss", "mode": "scene", "base_preset": "skin1",
//    "values": {"rho_d": 0.8, "f_s": [1, 0.9, 0.8], "ward_variant": "original", "L_all": false},
//    "fit": {"reference": "...", "train_error": 0.01, "heldout_error": 0.02}}
//
// - "format", "version", "name", "model", "mode" and "values" are required;
//   "base_preset" (a built-in preset, see presets.h) and "fit" are optional;
//   any other key is an error.
// - "values" holds parameters of the parameter table (params.h) that the
//   model reads, in either mode, or that such a parameter follows (eta for
//   OSS's eta_t and eta_b): Float a number, Color [r, g, b], Enum a choice
//   name, Bool true or false. Each is checked by set_param(). The material is
//   make_material(base_preset, values): the table's defaults, the base
//   preset, then the values (eta_t, eta_b follow a given eta unless given).
// - "fit" is any JSON object, kept as it is (the fitter's reference, errors,
//   free parameters, frames, ...).
//
// Numbers are written in the shortest form that reads back as the same
// double, so a written file reads back bit-exact.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "oss/models.h"  // Model, Material

namespace oss {

inline constexpr std::string_view kPresetFileFormat = "oss-preset";
inline constexpr int kPresetFileVersion = 1;

struct PresetFile {
  std::string name;  // what the preset is called (any text)
  Model model = Model::oss;
  std::string mode = "scene";  // "scene" or "exact" (README "The two modes")
  std::string base_preset;     // a built-in preset, or "" for none
  Material material;           // read: validated; write: must validate
  std::string fit_json;        // the "fit" object as JSON text, or "" for none
};

// The parameters a preset file of `model` holds, in table order: those the
// model reads in either mode, and those that one of them follows.
std::vector<const ParamInfo*> preset_file_params(Model model);

// Reads and checks a preset file. Every problem (a missing or unreadable
// file, text that is not JSON with the parser's position, a wrong format or
// version, an unknown or missing key, a value of the wrong type or out of
// range, a parameter the model does not read) throws one line of
// std::invalid_argument that names the file and the key and says what was
// expected; nothing is returned then.
PresetFile read_preset_file(const std::string& path);

// The file's text for a preset: the values of preset_file_params(model),
// one per line. Throws std::invalid_argument for a material out of range,
// an unknown mode or base preset, a name that is not UTF-8, or a fit_json
// that is not a JSON object.
std::string preset_file_text(const PresetFile& preset);

// Writes preset_file_text() with oss::write_file_atomic (oss/output_files.h):
// a regular file (or none) through a temporary file beside it, flushed to
// disk, then renamed over it, its permissions kept (a new file's: 0666 less
// the umask); a symlink written through; a character device or FIFO written
// into; a socket or block device refused. A failure (std::runtime_error
// "preset file 'PATH': cannot be written (STEP): REASON", or the
// std::invalid_argument above) leaves no temporary file and an existing
// file at `path` as it was.
void write_preset_file(const std::string& path, const PresetFile& preset);

}  // namespace oss
