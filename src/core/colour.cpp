#include "brickkit/colour.hpp"

#include "brickkit/errors.hpp"

namespace brickkit {

const std::vector<NamedColour>& Palette() {
  // Approximations of LEGO's colour chart (sRGB), scaled to [0, 1].
  static const std::vector<NamedColour> palette = {
      {"red", {0.706, 0.000, 0.000}},    {"blue", {0.000, 0.341, 0.651}},
      {"green", {0.000, 0.522, 0.169}},  {"yellow", {0.980, 0.784, 0.039}},
      {"orange", {0.839, 0.475, 0.137}}, {"white", {0.957, 0.957, 0.957}},
      {"black", {0.106, 0.165, 0.204}},  {"magenta", {0.816, 0.196, 0.569}},
      {"cyan", {0.000, 0.624, 0.780}},   {"light_grey", {0.627, 0.647, 0.663}},
  };
  return palette;
}

const NamedColour& ColourByName(const std::string& name) {
  std::string known;
  for (const NamedColour& c : Palette()) {
    if (c.name == name) return c;
    known += (known.empty() ? "" : ", ") + c.name;
  }
  throw InputError("unknown colour '" + name + "' (known: " + known + ")");
}

}  // namespace brickkit
