// The named colours of the cell: the brick colours and those of distractors.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace brickkit {

struct NamedColour {
  std::string name;
  Eigen::Vector3d rgb;  // linear-ish sRGB in [0, 1], as given to the renderer
};

// The palette the scenes draw from: red, blue, green, yellow, orange, white, black, magenta,
// cyan, light_grey. Values approximate LEGO's plastic colours.
const std::vector<NamedColour>& Palette();

// The palette entry of that name; throws InputError listing the known names otherwise.
const NamedColour& ColourByName(const std::string& name);

}  // namespace brickkit
