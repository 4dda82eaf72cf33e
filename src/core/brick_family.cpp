#include "brickkit/brick_family.hpp"

#include "brickkit/errors.hpp"

namespace brickkit {

namespace {
BrickSize Make(int w, int l) {
  BrickSize s;
  s.name = std::to_string(w) + "x" + std::to_string(l);
  s.studs_w = w;
  s.studs_l = l;
  s.length = kStudPitch * l - 0.0002;
  s.width = kStudPitch * w - 0.0002;
  s.height = kBrickHeight;
  // A 2x4 brick is about 2.3 g; hollow bricks scale roughly with their stud count.
  s.mass = 0.0023 * (w * l) / 8.0;
  return s;
}
}  // namespace

const std::vector<BrickSize>& BrickFamily() {
  static const std::vector<BrickSize> family = {Make(1, 2), Make(2, 2), Make(1, 4),
                                                Make(2, 3), Make(2, 4), Make(2, 6)};
  return family;
}

const BrickSize& BrickSizeByName(const std::string& name) {
  std::string known;
  for (const BrickSize& s : BrickFamily()) {
    if (s.name == name) return s;
    known += (known.empty() ? "" : ", ") + s.name;
  }
  throw InputError("unknown brick size '" + name + "' (known: " + known + ")");
}

}  // namespace brickkit
