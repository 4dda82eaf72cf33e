#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "brickkit/errors.hpp"
#include "brickkit/perception.hpp"

namespace brickkit {

namespace {

constexpr double kPitch = 0.008;    // LEGO stud pitch, m
constexpr double kPlay = 0.0002;    // a brick is 0.2 mm shorter than n pitches
constexpr double kHeight = 0.0096;  // LEGO brick height, m

FamilyMember Lego(int w, int l, double pitch, double height) {
  return {std::to_string(w) + "x" + std::to_string(l), l * pitch - kPlay, w * pitch - kPlay,
          height};
}

std::vector<FamilyMember> FamilyPreset(const std::string& name) {
  const std::vector<std::pair<int, int>> members = {{1, 2}, {2, 2}, {1, 4}, {2, 3}, {2, 4}, {2, 6}};
  std::vector<FamilyMember> family;
  const bool duplo = name == "duplo";
  for (auto [w, l] : members) {
    family.push_back(duplo ? Lego(w, l, 2 * kPitch, 2 * kHeight) : Lego(w, l, kPitch, kHeight));
  }
  return family;
}

std::string Where(const std::string& path, const YAML::Node& n) {
  return path + ":" + std::to_string(n.Mark().line + 1);
}

double Number(const YAML::Node& n, const std::string& field, const std::string& path) {
  ThrowUnless(n.IsScalar(), Where(path, n) + ": field '" + field + "' must be a number");
  try {
    const double v = n.as<double>();
    ThrowUnless(std::isfinite(v), Where(path, n) + ": field '" + field + "' is not finite");
    return v;
  } catch (const YAML::BadConversion&) {
    throw InputError(Where(path, n) + ": field '" + field + "' is not a number");
  }
}

std::vector<double> Numbers(const YAML::Node& n, size_t count, const std::string& field,
                            const std::string& path) {
  ThrowUnless(n.IsSequence() && n.size() == count, Where(path, n) + ": field '" + field +
                                                       "' must be a list of " +
                                                       std::to_string(count) + " numbers");
  std::vector<double> out;
  for (const YAML::Node& e : n) out.push_back(Number(e, field, path));
  return out;
}

void CheckKeys(const YAML::Node& map, const std::set<std::string>& known, const std::string& what,
               const std::string& path) {
  ThrowUnless(map.IsMap(), Where(path, map) + ": " + what + " must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    ThrowUnless(known.count(key) > 0,
                Where(path, kv.first) + ": unknown field '" + key + "' in " + what);
  }
}

ColourClass ParseColour(const YAML::Node& n, const std::string& path) {
  CheckKeys(n,
            {"name", "rgb", "hue_tolerance_deg", "min_chroma_deg", "min_value", "dark_value",
             "dark_min_chroma_deg", "core_min_chroma_deg"},
            "colour", path);
  ThrowUnless(n["name"].IsScalar(), Where(path, n) + ": colour needs a 'name'");
  ColourClass c;
  c.name = n["name"].as<std::string>();
  ThrowUnless(n["rgb"].IsDefined(), Where(path, n) + ": colour '" + c.name + "' needs 'rgb'");
  const auto rgb = Numbers(n["rgb"], 3, "rgb", path);
  c.rgb = {rgb[0], rgb[1], rgb[2]};
  ThrowUnless(c.rgb.minCoeff() >= 0 && c.rgb.maxCoeff() > 0,
              Where(path, n["rgb"]) + ": 'rgb' must be non-negative and not black");
  if (n["hue_tolerance_deg"]) c.hue_tolerance_deg = Number(n["hue_tolerance_deg"], "hue", path);
  if (n["min_chroma_deg"]) c.min_chroma_deg = Number(n["min_chroma_deg"], "chroma", path);
  if (n["min_value"]) c.min_value = Number(n["min_value"], "min_value", path);
  if (n["dark_value"]) c.dark_value = Number(n["dark_value"], "dark_value", path);
  if (n["dark_min_chroma_deg"])
    c.dark_min_chroma_deg = Number(n["dark_min_chroma_deg"], "dark_min_chroma_deg", path);
  if (n["core_min_chroma_deg"])
    c.core_min_chroma_deg = Number(n["core_min_chroma_deg"], "core_min_chroma_deg", path);
  ThrowUnless(c.hue_tolerance_deg > 0 && c.hue_tolerance_deg < 180,
              Where(path, n) + ": hue_tolerance_deg must be in (0, 180)");
  return c;
}

}  // namespace

PerceptionConfig DefaultPerceptionConfig() {
  PerceptionConfig c;
  // Thresholds measured on the palette (hues on the opponent plane: red 0, orange 29,
  // magenta -37, palette blue -152, cyan -169, black -157 at low chroma, light grey at 3 deg
  // of chroma) and on the real photographs, whose white-balanced blue peaks at -138..-144
  // while rendered blue peaks at -152..-158. Blue's reference hue sits between them (-147,
  // accepting -160..-134), which leaves cyan 9 deg outside instead of inside a symmetric
  // tolerance around the palette blue. Blue needs chroma >= 10 (>= 22 below value 0.45):
  // rendered black plastic (chroma 12-17, value ~0.22) and grey shadows tinted blue by white
  // balance against a warm-lit table (chroma 8-10) are not blue; real blue reads 17-33, washed
  // out by glare 11-14. A blue blob needs a core of pixels at chroma >= 12 (see ColourClass).
  c.colours = {
      {"red", {0.706, 0.0, 0.0}, 14.0, 8.0, 0.10, 0.5, 8.0},
      {"blue", {0.0, 0.296, 0.651}, 13.0, 10.0, 0.10, 0.45, 22.0, 12.0},
  };
  c.family = FamilyPreset("lego");
  return c;
}

void KeepStockedFamily(const std::vector<std::string>& stock, const std::string& what,
                       PerceptionConfig* config) {
  if (stock.empty()) return;
  for (const std::string& name : stock) {
    const bool known = std::any_of(config->family.begin(), config->family.end(),
                                   [&](const FamilyMember& m) { return m.name == name; });
    ThrowUnless(known, what + ": stocked size " + name + " is not in the perception family");
  }
  std::vector<FamilyMember> kept;
  for (const FamilyMember& m : config->family)
    if (std::find(stock.begin(), stock.end(), m.name) != stock.end()) kept.push_back(m);
  config->family = std::move(kept);
}

PerceptionConfig LoadPerceptionConfig(const std::string& path) {
  ThrowUnless(std::filesystem::is_regular_file(path), path + ": config file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  PerceptionConfig c = DefaultPerceptionConfig();
  if (root.IsNull()) return c;
  CheckKeys(root,
            {"colours", "family", "table", "roi", "white_balance", "downsample", "min_area_frac",
             "min_fill", "max_aspect", "size_tolerance"},
            "config", path);
  try {
    if (const YAML::Node n = root["colours"]) {
      ThrowUnless(n.IsSequence() && n.size() > 0 && n.size() < 250,
                  Where(path, n) + ": 'colours' must be a non-empty list");
      c.colours.clear();
      for (const YAML::Node& e : n) c.colours.push_back(ParseColour(e, path));
    }
    if (const YAML::Node n = root["family"]) {
      if (n.IsScalar()) {
        const std::string name = n.as<std::string>();
        ThrowUnless(name == "lego" || name == "duplo",
                    Where(path, n) + ": family must be 'lego', 'duplo' or a list");
        c.family = FamilyPreset(name);
      } else {
        ThrowUnless(n.IsSequence(), Where(path, n) + ": 'family' must be a name or a list");
        c.family.clear();
        for (const YAML::Node& e : n) {
          CheckKeys(e, {"name", "length", "width", "height"}, "family member", path);
          FamilyMember s;
          s.name = e["name"] ? e["name"].as<std::string>() : "";
          s.length = Number(e["length"], "length", path);
          s.width = Number(e["width"], "width", path);
          s.height = Number(e["height"], "height", path);
          ThrowUnless(s.width > 0 && s.length >= s.width && s.height > 0,
                      Where(path, e) + ": need length >= width > 0 and height > 0");
          c.family.push_back(s);
        }
      }
    }
    if (const YAML::Node n = root["table"]) {
      CheckKeys(n, {"x_min", "x_max", "y_min", "y_max", "z"}, "table", path);
      if (n["x_min"]) c.table.x_min = Number(n["x_min"], "x_min", path);
      if (n["x_max"]) c.table.x_max = Number(n["x_max"], "x_max", path);
      if (n["y_min"]) c.table.y_min = Number(n["y_min"], "y_min", path);
      if (n["y_max"]) c.table.y_max = Number(n["y_max"], "y_max", path);
      if (n["z"]) c.table.z = Number(n["z"], "z", path);
      ThrowUnless(c.table.x_min < c.table.x_max && c.table.y_min < c.table.y_max,
                  Where(path, n) + ": table region is empty");
    }
    if (const YAML::Node n = root["roi"]) {
      const auto r = Numbers(n, 4, "roi", path);
      ThrowUnless(r[2] > 0 && r[3] > 0, Where(path, n) + ": roi is [x, y, width, height]");
      c.roi = cv::Rect(static_cast<int>(r[0]), static_cast<int>(r[1]), static_cast<int>(r[2]),
                       static_cast<int>(r[3]));
    }
    if (const YAML::Node n = root["white_balance"]) {
      ThrowUnless(n.IsScalar(), Where(path, n) + ": white_balance must be true or false");
      c.white_balance = n.as<bool>();
    }
    if (const YAML::Node n = root["downsample"]) {
      const double d = Number(n, "downsample", path);
      ThrowUnless(d == 0 || d == 1 || d == 2 || d == 4,
                  Where(path, n) + ": downsample must be 0 (auto), 1, 2 or 4");
      c.downsample = static_cast<int>(d);
    }
    if (const YAML::Node n = root["min_area_frac"])
      c.min_area_frac = Number(n, "min_area_frac", path);
    if (const YAML::Node n = root["min_fill"]) c.min_fill = Number(n, "min_fill", path);
    if (const YAML::Node n = root["max_aspect"]) c.max_aspect = Number(n, "max_aspect", path);
    if (const YAML::Node n = root["size_tolerance"])
      c.size_tolerance = Number(n, "size_tolerance", path);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return c;
}

}  // namespace brickkit
