// Preset files (oss/preset_file.h): bit-exact round trips of every built-in
// preset and of random in-range materials for every model and mode, one
// line of std::invalid_argument naming the file and the key for every kind
// of bad file, and an atomic write that keeps the earlier file when writing
// fails.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "oss/models.h"
#include "oss/preset_file.h"
#include "oss/presets.h"
#include "temp_dir_test.h"

namespace oss {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed after it.
class PresetFileTest : public oss_test::TempDirTest {
 protected:
  PresetFileTest() : TempDirTest("oss-preset-test-") {}

  static std::string read_text(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  // The names in the folder (a failed write must leave no temporary).
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

// Bit-exact equality of every parameter a preset file of `model` holds.
void expect_same_values(const Material& a, const Material& b, Model model, const std::string& what) {
  for (const ParamInfo* p : preset_file_params(model)) {
    const ParamValue va = get_param(a, p->name), vb = get_param(b, p->name);
    if (auto* x = std::get_if<double>(&va)) {
      const double y = std::get<double>(vb);
      EXPECT_EQ(std::memcmp(x, &y, sizeof y), 0) << what << ": " << p->name << " " << *x << " != " << y;
    } else if (auto* c = std::get_if<Vec3>(&va)) {
      const Vec3 d = std::get<Vec3>(vb);
      for (int i = 0; i < 3; ++i)
        EXPECT_EQ(std::memcmp(&(*c)[i], &d[i], sizeof(double)), 0) << what << ": " << p->name << "[" << i << "]";
    } else {
      EXPECT_EQ(std::get<std::string>(va), std::get<std::string>(vb)) << what << ": " << p->name;
    }
  }
}

constexpr Model kAllModels[] = {Model::brdf, Model::bssrdf, Model::oss};

TEST(PresetFileParams, EachModelHoldsWhatItReadsAndWhatThatFollows) {
  auto names = [](Model m) {
    std::vector<std::string> out;
    for (const ParamInfo* p : preset_file_params(m)) out.emplace_back(p->name);
    return out;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(names(Model::brdf),
            (V{"sigma_a", "sigma_s", "eta", "alpha_x", "alpha_y", "rho_s", "ward_variant", "texture_color"}));
  EXPECT_EQ(names(Model::bssrdf), (V{"sigma_a", "sigma_s", "eta", "k", "fresnel", "mm_per_unit"}));
  // eta: OSS reads eta_t and eta_b, which follow it.
  EXPECT_EQ(names(Model::oss),
            (V{"sigma_a", "sigma_s", "eta", "eta_t", "eta_b", "g", "d", "alpha_x", "alpha_y", "rho_s", "ward_variant",
               "rho_d", "rho_ts", "f_s", "dL_min", "L_all", "mm_per_unit"}));
}

TEST_F(PresetFileTest, EveryBuiltInPresetRoundTripsBitExactForEveryModelAndMode) {
  int files = 0;
  for (const Preset& preset : presets())
    for (Model model : kAllModels)
      for (const char* mode : {"scene", "exact"}) {
        PresetFile in;
        in.name = std::string(preset.name) + " " + std::string(model_name(model));
        in.model = model;
        in.mode = mode;
        in.base_preset = std::string(preset.name);
        in.material = make_material(preset.name);
        const std::string p = path(std::string(preset.name) + "-" + std::string(model_name(model)) + mode + ".json");
        write_preset_file(p, in);
        const PresetFile out = read_preset_file(p);
        EXPECT_EQ(out.name, in.name);
        EXPECT_EQ(out.model, model);
        EXPECT_EQ(out.mode, mode);
        EXPECT_EQ(out.base_preset, in.base_preset);
        EXPECT_EQ(out.fit_json, "");
        expect_same_values(out.material, in.material, model, p);
        // Written again, the text is the same.
        EXPECT_EQ(preset_file_text(out), read_text(p)) << p;
        ++files;
      }
  EXPECT_EQ(files, static_cast<int>(presets().size()) * 6);
}

// A random value of a row: uniform in its range, with every mantissa bit
// random (so that a written number must keep all 17 digits), and now and
// then a bound itself or the double next to it.
ParamValue random_value(const ParamInfo& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto number = [&] {
    const double lo = p.min_exclusive ? std::nextafter(p.min, p.max) : p.min;
    switch (rng() % 8) {
      case 0:
        return lo;
      case 1:
        return p.max;
      case 2:
        return std::nextafter(p.max, p.min);
      case 3: {  // log-uniform over 12 decades: small values too
        if (lo < 0) return lo + (p.max - lo) * u(rng);
        const double a = std::max(lo, p.max * 1e-12);
        return std::min(p.max, std::max(lo, a * std::pow(p.max / a, u(rng))));
      }
      default:
        return std::min(p.max, std::max(lo, lo + (p.max - lo) * u(rng)));
    }
  };
  switch (p.type) {
    case ParamType::Float:
      return number();
    case ParamType::Color: {
      const double r = number(), g = number(), b = number();
      return Vec3(r, g, b);
    }
    case ParamType::Enum: {
      const auto choices = param_choices(p);
      return std::string(choices[rng() % choices.size()]);
    }
    case ParamType::Bool:
      return (rng() & 1) ? 1.0 : 0.0;
  }
  return 0.0;
}

TEST_F(PresetFileTest, RandomInRangeMaterialsRoundTripBitExact) {
  std::mt19937_64 rng(20141);
  int files = 0;
  for (int i = 0; i < 300; ++i) {
    const Model model = kAllModels[i % 3];
    Material m = make_material();
    for (const auto& p : param_table()) set_param(m, p.name, random_value(p, rng));
    if (model != Model::oss &&
        std::min({m.sigma_a.x + m.sigma_s.x, m.sigma_a.y + m.sigma_s.y, m.sigma_a.z + m.sigma_s.z}) < kMinExtinction)
      continue;  // the dipole refuses it (tested below)
    PresetFile in{"random " + std::to_string(i),
                  model,
                  (i & 1) ? "exact" : "scene",
                  "",
                  m,
                  R"({"reference":"random","train_error":0.125,"frames":[1,31]})"};
    const std::string p = path("random.json");
    write_preset_file(p, in);
    const PresetFile out = read_preset_file(p);
    expect_same_values(out.material, m, model, "random material " + std::to_string(i));
    EXPECT_EQ(out.fit_json, in.fit_json);
    ++files;
  }
  EXPECT_GT(files, 270);
}

TEST_F(PresetFileTest, AHandWrittenFileReadsAsTheTableSays) {
  const std::string p = write_file("hand.json", R"({
    "format": "oss-preset", "version": 1, "name": "fitted skin", "model": "oss", "mode": "exact",
    "base_preset": "skin1",
    "values": {"eta": 1.4, "rho_d": 0.75, "f_s": [1, 0.5, 0.25], "ward_variant": "duer", "L_all": true},
    "fit": {"reference": "out/demo/exr", "train_error": 0.031, "heldout_error": 0.042,
            "free": ["rho_d", "f_s"], "frames": {"train": [1, 31], "heldout": [61]}}
  })");
  const PresetFile f = read_preset_file(p);
  EXPECT_EQ(f.name, "fitted skin");
  EXPECT_EQ(f.model, Model::oss);
  EXPECT_EQ(f.mode, "exact");
  EXPECT_EQ(f.base_preset, "skin1");
  const Material skin = make_material("skin1");
  EXPECT_EQ(f.material.sigma_a, skin.sigma_a);  // from the base preset
  EXPECT_EQ(f.material.rho_d, 0.75);
  EXPECT_EQ(f.material.f_s, Vec3(1, 0.5, 0.25));
  EXPECT_EQ(f.material.ward_variant, WardVariant::duer);
  EXPECT_TRUE(f.material.L_all);
  EXPECT_EQ(f.material.eta_t, 1.4);  // follows eta
  EXPECT_EQ(f.material.eta_b, 1.4);
  EXPECT_EQ(f.material.rho_s, make_material().rho_s);  // the table's default
  // The fit is kept as it was, keys in the file's order.
  EXPECT_EQ(f.fit_json, R"({"reference":"out/demo/exr","train_error":0.031,"heldout_error":0.042,)"
                        R"("free":["rho_d","f_s"],"frames":{"train":[1,31],"heldout":[61]}})");
}

// --- bad files ------------------------------------------------------------

const char* kGood =
    R"({"format": "oss-preset", "version": 1, "name": "n", "model": "oss", "mode": "scene", "values": {"rho_d": 0.5}})";

// The message of reading `text`, which must fail with one line naming the file.
std::string error_of(const std::string& p) {
  try {
    read_preset_file(p);
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("preset file '" + p + "': ", 0), 0u) << msg;
    return msg.substr(std::string("preset file '" + p + "': ").size());
  }
  ADD_FAILURE() << p << " was read";
  return "";
}

// `replace` applied to kGood: {from, to}.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

struct BadCase {
  const char* what;
  std::string text;
  std::string message;  // the whole message after "preset file 'PATH': "
};

TEST_F(PresetFileTest, EveryBadFileIsOneLineNamingTheFileAndTheKey) {
  const std::string oss_params =
      "sigma_a, sigma_s, eta, eta_t, eta_b, g, d, alpha_x, alpha_y, rho_s, ward_variant, rho_d, rho_ts, f_s, dL_min, "
      "L_all, mm_per_unit";
  const std::vector<BadCase> cases = {
      {"unknown top-level key", edited(R"("mode": "scene",)", R"("mode": "scene", "colour": 1,)"),
       "unknown key 'colour': expected one of format, version, name, model, mode, base_preset, values, fit"},
      {"unknown parameter", edited(R"({"rho_d": 0.5})", R"({"rho_d": 0.5, "rho_x": 1})"),
       "unknown key 'values.rho_x': expected a parameter of model 'oss': " + oss_params},
      {"out of range", edited(R"({"rho_d": 0.5})", R"({"rho_d": 11})"),
       "key 'values.rho_d': parameter 'rho_d' = 11 is out of range: expected 0 <= rho_d <= 10"},
      {"out of range in a channel", edited(R"({"rho_d": 0.5})", R"({"f_s": [1, -0.5, 1]})"),
       "key 'values.f_s': parameter 'f_s' = (1, -0.5, 1) is out of range in channel G (-0.5): expected "
       "0 <= f_s <= 10 per channel"},
      {"exclusive bound", edited(R"({"rho_d": 0.5})", R"({"mm_per_unit": 0})"),
       "key 'values.mm_per_unit': parameter 'mm_per_unit' = 0 is out of range: expected 0 < mm_per_unit <= 1e+09 "
       "(mm/unit)"},
      {"the dipole's extinction floor",
       edited(R"("model": "oss", "mode": "scene", "values": {"rho_d": 0.5})",
              R"("model": "bssrdf", "mode": "scene", "values": {"sigma_a": [0, 0, 0], "sigma_s": [1, 0, 1]})"),
       "key 'values': parameters 'sigma_a' + 'sigma_s' = 0 in channel G: expected sigma_a + sigma_s >= 0.001 "
       "(mm^-1, a mean free path of at most 1 m) in every channel for the dipole"},
      {"a number as a string", edited(R"({"rho_d": 0.5})", R"({"rho_d": "0.5"})"),
       "key 'values.rho_d': expected a number, got a string (\"0.5\")"},
      {"a number as a boolean", edited(R"({"rho_d": 0.5})", R"({"rho_d": true})"),
       "key 'values.rho_d': expected a number, got a boolean (true)"},
      {"a colour of two", edited(R"({"rho_d": 0.5})", R"({"f_s": [1, 1]})"),
       "key 'values.f_s': expected a colour [r, g, b] of three numbers, got an array ([1,1])"},
      {"a colour as a number", edited(R"({"rho_d": 0.5})", R"({"f_s": 1})"),
       "key 'values.f_s': expected a colour [r, g, b] of three numbers, got a number (1)"},
      {"a choice as a number", edited(R"({"rho_d": 0.5})", R"({"ward_variant": 1})"),
       "key 'values.ward_variant': expected one of \"original\", \"duer\", \"balanced\" (a string), got a number (1)"},
      {"an unknown choice", edited(R"({"rho_d": 0.5})", R"({"ward_variant": "ward\n"})"),
       "key 'values.ward_variant': parameter 'ward_variant' = 'ward\\x0a' is not one of: original, duer, balanced"},
      {"a bool as a number", edited(R"({"rho_d": 0.5})", R"({"L_all": 1})"),
       "key 'values.L_all': expected true or false, got a number (1)"},
      {"values not an object", edited(R"({"rho_d": 0.5})", R"([0.5])"),
       "key 'values': expected an object of parameter values, got an array ([0.5])"},
      {"missing values", edited(R"(, "values": {"rho_d": 0.5})", ""),
       "key 'values' is missing: expected an object of parameter values"},
      {"name not a string", edited(R"("name": "n")", R"("name": 3)"),
       "key 'name': expected the preset's name (a string), got a number (3)"},
      {"missing name", edited(R"("name": "n", )", ""), "key 'name' is missing: expected the preset's name (a string)"},
      {"wrong model", edited(R"("model": "oss")", R"("model": "phong")"),
       "key 'model': unknown model 'phong': expected one of: brdf, bssrdf, oss"},
      {"model not a string", edited(R"("model": "oss")", R"("model": null)"),
       "key 'model': expected one of \"brdf\", \"bssrdf\", \"oss\", got null"},
      {"missing model", edited(R"("model": "oss", )", ""),
       "key 'model' is missing: expected one of \"brdf\", \"bssrdf\", \"oss\""},
      {"a parameter of another model", edited(R"({"rho_d": 0.5})", R"({"rho_d": 0.5, "k": 2})"),
       "key 'values.k': parameter 'k' is not read by model 'oss': expected one of its parameters: " + oss_params},
      {"an OSS parameter in a BRDF file", edited(R"("model": "oss")", R"("model": "brdf")"),
       "key 'values.rho_d': parameter 'rho_d' is not read by model 'brdf': expected one of its parameters: "
       "sigma_a, sigma_s, eta, alpha_x, alpha_y, rho_s, ward_variant, texture_color"},
      {"wrong mode", edited(R"("mode": "scene")", R"("mode": "lit")"),
       "key 'mode': expected \"scene\" or \"exact\", got a string (\"lit\")"},
      {"missing mode", edited(R"("mode": "scene",)", ""), "key 'mode' is missing: expected \"scene\" or \"exact\""},
      {"unknown base preset", edited(R"("mode": "scene",)", R"("mode": "scene", "base_preset": "skin3",)"),
       "key 'base_preset': unknown preset 'skin3'; known presets: apple, chicken1, chicken2, cream, ketchup, marble, "
       "potato, skimmilk, skin1, skin2, spectralon, wholemilk, white_coated, paper_skin (calibrated), each also as "
       "'<name>-paper' with the paper's values"},
      {"base preset not a string", edited(R"("mode": "scene",)", R"("mode": "scene", "base_preset": null,)"),
       "key 'base_preset': expected the name of a built-in preset, got null"},
      {"fit not an object", edited(R"("mode": "scene",)", R"("mode": "scene", "fit": [1],)"),
       "key 'fit': expected an object (the fit's reference, errors, free parameters, ...), got an array ([1])"},
      {"wrong format", edited(R"("format": "oss-preset")", R"("format": "oss-job")"),
       "key 'format': expected \"oss-preset\" (an OSS preset file), got a string (\"oss-job\")"},
      {"missing format", edited(R"("format": "oss-preset", )", ""),
       "key 'format' is missing: expected \"oss-preset\" (an OSS preset file)"},
      {"a newer version", edited(R"("version": 1)", R"("version": 2)"),
       "key 'version': expected 1 (this build reads version 1 of the format), got a number (2)"},
      {"a version as a string", edited(R"("version": 1)", R"("version": "1")"),
       "key 'version': expected 1 (this build reads version 1 of the format), got a string (\"1\")"},
      {"missing version", edited(R"("version": 1, )", ""),
       "key 'version' is missing: expected 1 (this build reads version 1 of the format)"},
      {"a repeated key", edited(R"({"rho_d": 0.5})", R"({"rho_d": 0.5, "rho_d": 0.6})"),
       "key 'values.rho_d': appears twice in the same object: expected each key once"},
      {"not an object", "[1, 2]", "expected a JSON object (an OSS preset file) at the top level, got an array ([1,2])"},
      {"truncated", std::string(kGood).substr(0, 70),
       "is not valid JSON: parse error at line 1, column 71: syntax error while parsing object key - invalid string: "
       "missing closing quote; last read: '\"m'; expected string literal"},
      {"not JSON", "name = \"skin\"\n",
       "is not valid JSON: parse error at line 1, column 2: syntax error while parsing value - invalid literal; "
       "last read: 'na'"},
      {"empty", "",
       "is not valid JSON: parse error at line 1, column 1: syntax error while parsing value - unexpected end of "
       "input; expected '[', '{', or a literal"},
      {"a number overflow", edited(R"({"rho_d": 0.5})", R"({"rho_d": 1e999})"),
       "is not valid JSON: number overflow parsing '1e999'"},
  };
  for (const BadCase& c : cases) {
    const std::string p = write_file("bad.json", c.text);
    EXPECT_EQ(error_of(p), c.message) << c.what << ":\n" << c.text;
  }
  // The good file the cases are made from reads.
  EXPECT_EQ(read_preset_file(write_file("good.json", kGood)).material.rho_d, 0.5);
}

TEST_F(PresetFileTest, ATruncatedWrittenFileIsAParseErrorWithItsPosition) {
  PresetFile in{"skin", Model::oss, "scene", "skin1", make_material("skin1"), R"({"train_error":0.5})"};
  write_preset_file(path("full.json"), in);
  const std::string text = read_text(path("full.json"));
  for (std::size_t cut : {text.size() / 3, text.size() / 2, text.size() - 2}) {
    const std::string msg = error_of(write_file("cut.json", text.substr(0, cut)));
    EXPECT_EQ(msg.rfind("is not valid JSON: parse error at line ", 0), 0u) << msg;
  }
}

TEST_F(PresetFileTest, AMissingFileAFolderAndABadNameAreOneLine) {
  EXPECT_EQ(error_of(path("none.json")), "cannot be read: No such file or directory");
  EXPECT_EQ(error_of(dir_.string()), "cannot be read: it is a directory, not a preset file");
  // A newline in the name does not split the message.
  const std::string odd = path("a\nb.json");
  try {
    read_preset_file(odd);
    ADD_FAILURE() << "read";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "preset file '" + dir_.string() +
                                         "/a\\x0ab.json': cannot be read: No such file "
                                         "or directory");
  }
}

// --- writing --------------------------------------------------------------

PresetFile skin(const std::string& name) { return {name, Model::oss, "scene", "skin1", make_material("skin1"), ""}; }

TEST_F(PresetFileTest, TheWrittenTextHasOneValuePerLineAndShortestNumbers) {
  PresetFile in = skin("skin \"fitted\"");
  in.material.rho_d = 0.1 + 0.2;  // 0.30000000000000004: all 17 digits are needed
  in.fit_json = R"({"reference":"gt","train_error":0.5})";
  const std::string text = preset_file_text(in);
  EXPECT_NE(text.find("\n  \"format\": \"oss-preset\",\n  \"version\": 1,\n  \"name\": \"skin \\\"fitted\\\"\",\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\n    \"sigma_a\": [0.032, 0.17, 0.48],\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n    \"rho_d\": 0.30000000000000004,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n    \"ward_variant\": \"original\",\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n    \"L_all\": false,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n  \"fit\": {\n    \"reference\": \"gt\",\n    \"train_error\": 0.5\n  }\n}\n"),
            std::string::npos)
      << text;
}

TEST_F(PresetFileTest, WritingRefusesABadPresetBeforeTouchingTheFile) {
  const std::string p = path("kept.json");
  write_preset_file(p, skin("old"));
  const std::string before = read_text(p);
  const std::string head = "preset file '" + p + "': ";
  // Each case: what spoils a good preset, and the message (or, where it
  // lists the table or quotes the parser, the start of the message).
  struct Case {
    std::function<void(PresetFile&)> spoil;
    std::string message;
    bool whole;
  };
  const std::vector<Case> cases = {
      {[](PresetFile& f) { f.material.rho_d = 11; },
       "parameter 'rho_d' = 11 is out of range: expected 0 <= rho_d <= 10", true},
      {[](PresetFile& f) { f.mode = "lit"; }, "mode 'lit': expected \"scene\" or \"exact\"", true},
      {[](PresetFile& f) { f.base_preset = "skin3"; }, "unknown preset 'skin3'; known presets: apple", false},
      {[](PresetFile& f) { f.fit_json = "[1]"; }, "fit: expected a JSON object, got an array ([1])", true},
      {[](PresetFile& f) { f.fit_json = "{\"a\":"; }, "fit is not valid JSON: ", false},
      {[](PresetFile& f) { f.name = "bad \xff utf-8"; }, "name 'bad \xff utf-8': expected text in UTF-8", true},
      // The dipole's albedo needs an extinction (OSS's eq. 5 does not).
      {[](PresetFile& f) {
         f.model = Model::brdf;
         f.material.sigma_a = f.material.sigma_s = Vec3(0.0);
       },
       "parameters 'sigma_a' + 'sigma_s' = 0 in channel R", false},
  };
  for (const Case& c : cases) {
    PresetFile bad = skin("new");
    c.spoil(bad);
    std::string message = "written";
    try {
      write_preset_file(p, bad);
    } catch (const std::invalid_argument& e) {
      message = e.what();
    }
    if (c.whole)
      EXPECT_EQ(message, head + c.message);
    else
      EXPECT_EQ(message.rfind(head + c.message, 0), 0u) << message;
  }
  EXPECT_EQ(read_text(p), before);
  EXPECT_EQ(listing(), std::vector<std::string>{"kept.json"});
}

TEST_F(PresetFileTest, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const std::string p = path("kept.json");
  write_preset_file(p, skin("old"));
  const std::string before = read_text(p);
  // A file size limit below the new file's size: write() fails half way
  // (EFBIG; SIGXFSZ ignored), as on a full disk.
  PresetFile big = skin("new");
  big.fit_json = "{\"notes\":\"" + std::string(8192, 'x') + "\"}";
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  struct rlimit small = old_limit;
  small.rlim_cur = 4096;
  auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_preset_file(p, big);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old_limit), 0);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(message, "preset file '" + p + "': cannot be written (writing): File too large");
  EXPECT_EQ(read_text(p), before);
  EXPECT_EQ(listing(), std::vector<std::string>{"kept.json"});
  // Without the limit the same preset is written, and replaces the old one.
  write_preset_file(p, big);
  EXPECT_EQ(read_preset_file(p).name, "new");
  EXPECT_EQ(listing(), std::vector<std::string>{"kept.json"});
}

TEST_F(PresetFileTest, AFailedRenameLeavesNoTemporary) {
  fs::create_directory(path("folder.json"));
  std::string message;
  try {
    write_preset_file(path("folder.json"), skin("x"));
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_EQ(message, "preset file '" + path("folder.json") +
                         "': cannot be written (renaming the temporary file over it): Is a directory");
  EXPECT_EQ(listing(), std::vector<std::string>{"folder.json"});
  try {
    write_preset_file(path("no/such/folder.json"), skin("x"));
    ADD_FAILURE() << "written";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "preset file '" + path("no/such/folder.json") +
                                         "': cannot be written (creating a temporary file in '" + path("no/such") +
                                         "'): No such file or directory");
  }
}

TEST_F(PresetFileTest, RewritingKeepsTheFilesPermissions) {
  const std::string p = path("mode.json");
  write_preset_file(p, skin("a"));
  ASSERT_EQ(::chmod(p.c_str(), 0640), 0);
  write_preset_file(p, skin("b"));
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(read_preset_file(p).name, "b");
}

}  // namespace
}  // namespace oss
