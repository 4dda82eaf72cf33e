#include "brickkit/scene.hpp"

#include <algorithm>

#include "brickkit/brick_family.hpp"
#include "brickkit/calibration.hpp"
#include "brickkit/charuco_board.hpp"
#include "brickkit/colour.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/paths.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {

namespace {

Eigen::Vector2d Vec2(const YamlField& f) {
  const auto v = f.AsDoubles(2);
  return {v[0], v[1]};
}
Eigen::Vector3d Vec3(const YamlField& f) {
  const auto v = f.AsDoubles(3);
  return {v[0], v[1], v[2]};
}

std::string Colour(const YamlField& f) {
  const std::string name = f.AsString();
  try {
    ColourByName(name);
  } catch (const InputError& e) {
    f.Fail(e.what());
  }
  return name;
}

std::vector<std::string> Colours(const YamlField& f) {
  std::vector<std::string> out;
  for (const YamlField& item : f.Items()) out.push_back(Colour(item));
  return out;
}

std::string SizeName(const YamlField& f) {
  try {
    return BrickSizeByName(f.AsString()).name;
  } catch (const InputError& e) {
    f.Fail(e.what());
  }
}

std::vector<std::string> Sizes(const YamlField& f) {
  std::vector<std::string> out;
  for (const YamlField& item : f.Items()) out.push_back(SizeName(item));
  if (out.empty()) f.Fail("needs at least one size");
  return out;
}

// A count range: whole numbers, 0 <= lo <= hi.
Range Count(const YamlField& f, Range fallback) {
  if (!f.defined()) return fallback;
  const Range r = f.AsRange();
  for (double v : r)
    if (v < 0 || v != static_cast<int>(v)) f.Fail("counts must be whole numbers >= 0");
  return r;
}

void Positive(const YamlField& f, double v) {
  if (!(v > 0)) f.Fail("must be positive");
}

void ReadTable(const YamlField& f, TableSpec& t) {
  if (!f.defined()) return;
  f.ExpectMap({"centre", "size", "thickness", "colour"});
  if (f["centre"].defined()) t.centre = Vec2(f["centre"]);
  if (f["size"].defined()) t.size = Vec2(f["size"]);
  if (t.size.minCoeff() <= 0) f["size"].Fail("must be positive");
  t.thickness = f.Get("thickness", t.thickness);
  Positive(f["thickness"], t.thickness);
  if (f["colour"].defined()) t.colour = Colour(f["colour"]);
}

void ReadRobot(const YamlField& f, RobotSpec& r) {
  if (!f.defined()) return;
  f.ExpectMap({"model", "q"});
  r.model = f.GetString("model", r.model);
  if (f["q"].defined()) r.q = f["q"].AsDoubles(7);
}

void ReadBin(const YamlField& f, BinSpec& b) {
  if (!f.defined()) return;
  f.ExpectMap({"centre", "size", "wall", "colour"});
  if (f["centre"].defined()) b.centre = Vec2(f["centre"]);
  if (f["size"].defined()) b.size = Vec3(f["size"]);
  b.wall = f.Get("wall", b.wall);
  if (b.size.minCoeff() <= 0 || b.wall <= 0 || 2 * b.wall >= b.size.head<2>().minCoeff())
    f.Fail("bin size and wall must be positive and the walls must leave room inside");
  if (f["colour"].defined()) b.colour = Colour(f["colour"]);
}

void ReadCamera(const YamlField& f, CameraSpec& c) {
  if (!f.defined()) return;
  f.ExpectMap({"position", "look_at", "fovy_deg", "width", "height", "jitter_position",
               "jitter_angle_deg", "noise_sigma", "supersample"});
  if (f["position"].defined()) c.position = Vec3(f["position"]);
  if (f["look_at"].defined()) c.look_at = Vec3(f["look_at"]);
  c.fovy_deg = f.Get("fovy_deg", c.fovy_deg);
  if (!(c.fovy_deg > 1 && c.fovy_deg < 170)) f["fovy_deg"].Fail("must be in (1, 170) degrees");
  c.width = f.GetInt("width", c.width);
  c.height = f.GetInt("height", c.height);
  if (c.width < 16 || c.height < 16 || c.width > 4096 || c.height > 4096)
    f.Fail("width and height must be within 16..4096 pixels");
  c.supersample = f.GetInt("supersample", c.supersample);
  if (c.supersample < 1 || c.supersample > 8) f["supersample"].Fail("must be within 1..8");
  if (c.width * c.supersample > 8192 || c.height * c.supersample > 8192)
    f["supersample"].Fail("renders wider or taller than 8192 pixels");
  c.jitter_position = f.Get("jitter_position", c.jitter_position);
  c.jitter_angle_deg = f.Get("jitter_angle_deg", c.jitter_angle_deg);
  c.noise_sigma = f.GetRange("noise_sigma", c.noise_sigma);
  if (c.jitter_position < 0 || c.jitter_angle_deg < 0 || c.noise_sigma[0] < 0)
    f.Fail("jitter and noise must be >= 0");
  if ((c.look_at - c.position).norm() < 1e-6) f["look_at"].Fail("equals the camera position");
}

void ReadLights(const YamlField& f, LightSpec& l) {
  if (!f.defined()) return;
  f.ExpectMap({"count", "intensity", "elevation_deg", "azimuth_deg", "temperature_k", "ambient",
               "shadows"});
  l.count = Count(f["count"], l.count);
  if (l.count[0] < 1 || l.count[1] > 4) f["count"].Fail("between 1 and 4 lights");
  l.intensity = f.GetRange("intensity", l.intensity);
  l.elevation_deg = f.GetRange("elevation_deg", l.elevation_deg);
  if (l.elevation_deg[0] < 5 || l.elevation_deg[1] > 90)
    f["elevation_deg"].Fail("must be within 5..90 degrees");
  l.azimuth_deg = f.GetRange("azimuth_deg", l.azimuth_deg);
  l.temperature_k = f.GetRange("temperature_k", l.temperature_k);
  if (l.temperature_k[0] < 1500 || l.temperature_k[1] > 12000)
    f["temperature_k"].Fail("must be within 1500..12000 K");
  l.ambient = f.GetRange("ambient", l.ambient);
  l.shadows = f.GetBool("shadows", l.shadows);
}

void ReadShadows(const YamlField& f, ShadowSpec& s) {
  if (!f.defined()) return;
  f.ExpectMap({"pole", "forearm_probability", "forearm_leave_s"});
  s.pole = f.GetBool("pole", s.pole);
  s.forearm_probability = f.Get("forearm_probability", s.forearm_probability);
  if (s.forearm_probability < 0 || s.forearm_probability > 1)
    f["forearm_probability"].Fail("must be a probability in [0, 1]");
  s.forearm_leave_s = f.GetRange("forearm_leave_s", s.forearm_leave_s);
  if (s.forearm_leave_s[0] < 0) f["forearm_leave_s"].Fail("must be >= 0");
}

void ReadBricks(const YamlField& f, SceneSpec& s) {
  if (!f.defined()) return;
  f.ExpectMap({"region", "min_gap", "groups", "clusters"});
  s.bricks_line = f.line();
  if (const YamlField r = f["region"]; r.defined()) {
    r.ExpectMap({"x", "y"});
    s.region_x = r.RequireField("x").AsRange();
    s.region_y = r.RequireField("y").AsRange();
  }
  s.min_gap = f.Get("min_gap", s.min_gap);
  if (s.min_gap < 0) f["min_gap"].Fail("must be >= 0");
  if (const YamlField g = f["groups"]; g.defined()) {
    for (const YamlField& item : g.Items()) {
      item.ExpectMap({"colour", "count", "sizes"});
      BrickGroup group;
      group.colour = Colour(item.RequireField("colour"));
      group.count = Count(item.RequireField("count"), {0, 0});
      group.sizes =
          item["sizes"].defined() ? Sizes(item["sizes"]) : std::vector<std::string>{"2x4"};
      group.line = item.line();
      s.bricks.push_back(group);
    }
  }
  if (const YamlField c = f["clusters"]; c.defined()) {
    c.ExpectMap({"count", "size", "same_colour"});
    s.clusters.count = Count(c["count"], s.clusters.count);
    s.clusters.size = Count(c["size"], s.clusters.size);
    if (s.clusters.size[0] < 2) c["size"].Fail("a cluster has at least 2 bricks");
    s.clusters.same_colour = c.GetBool("same_colour", s.clusters.same_colour);
  }
}

void ReadDistractors(const YamlField& f, DistractorSpec& d) {
  if (!f.defined()) return;
  f.ExpectMap({"brick_colours", "bricks", "cylinders", "tools", "shapes", "shape_colours"});
  if (f["brick_colours"].defined()) d.brick_colours = Colours(f["brick_colours"]);
  d.bricks = Count(f["bricks"], d.bricks);
  if (d.bricks[1] > 0 && d.brick_colours.empty())
    f["brick_colours"].Fail("needed when distractor bricks are asked for");
  d.cylinders = Count(f["cylinders"], d.cylinders);
  d.tools = Count(f["tools"], d.tools);
  d.shapes = Count(f["shapes"], d.shapes);
  if (f["shape_colours"].defined()) d.shape_colours = Colours(f["shape_colours"]);
}

bool OnTable(const TableSpec& t, double x, double y, double margin) {
  return std::abs(x - t.centre.x()) <= 0.5 * t.size.x() - margin &&
         std::abs(y - t.centre.y()) <= 0.5 * t.size.y() - margin;
}

void ReadEvents(const YamlField& f, SceneSpec& s) {
  if (!f.defined()) return;
  for (const YamlField& item : f.Items()) {
    item.ExpectMap({"time_s", "colour", "size", "xy", "yaw_deg"});
    BrickEvent e;
    e.time_s = item.Require("time_s");
    if (e.time_s < 0) item["time_s"].Fail("must be >= 0");
    e.colour = Colour(item.RequireField("colour"));
    if (item["size"].defined()) e.size = SizeName(item["size"]);
    e.xy = Vec2(item.RequireField("xy"));
    e.yaw_deg = item.Get("yaw_deg", 0.0);
    e.line = item.line();
    if (!OnTable(s.table, e.xy.x(), e.xy.y(), 0.02))
      item["xy"].Fail("the drop point is outside the table");
    s.events.push_back(e);
  }
}

void ReadCalibration(const YamlField& f, CalibrationSpec& c) {
  if (!f.defined()) return;
  f.ExpectMap({"board", "poses", "thickness", "held"});
  c.line = f.line();
  const std::string board = f.RequireField("board").AsString();
  c.board = board.starts_with('/') ? board : ProjectPath(board);
  try {
    LoadBoardSpec(c.board);
  } catch (const InputError& e) {
    f["board"].Fail(e.what());
  }
  c.thickness = f.Get("thickness", c.thickness);
  Positive(f["thickness"], c.thickness);
  auto pose = [](const YamlField& item) {
    item.ExpectMap({"xyz", "rpy_deg"});
    return PoseFromXyzRpy(Vec3(item.RequireField("xyz")), item["rpy_deg"].defined()
                                                              ? Vec3(item["rpy_deg"])
                                                              : Eigen::Vector3d::Zero());
  };
  for (const YamlField& item : f.RequireField("poses").Items()) c.poses.push_back(pose(item));
  if (c.poses.empty()) f["poses"].Fail("needs at least one pose");
  if (const YamlField h = f["held"]; h.defined()) {
    h.ExpectMap({"mount", "poses"});
    c.mount = pose(h.RequireField("mount"));
    for (const YamlField& item : h.RequireField("poses").Items())
      c.held_poses.push_back(pose(item));
  }
}

}  // namespace

SceneSpec LoadSceneSpec(const std::string& path) {
  const YamlField root = YamlField::LoadFile(path);
  root.ExpectMap({"name", "family", "physics", "table", "robot", "bin", "camera", "lights",
                  "shadows", "bricks", "distractors", "events", "calibration"});
  SceneSpec s;
  s.file = path;
  s.name = root.GetString("name", "scene");
  s.family = root.GetString("family", s.name);
  if (const YamlField p = root["physics"]; p.defined()) {
    p.ExpectMap({"timestep", "settle_s"});
    s.timestep = p.Get("timestep", s.timestep);
    if (!(s.timestep > 0 && s.timestep <= 0.01)) p["timestep"].Fail("must be in (0, 0.01] s");
    s.settle_s = p.Get("settle_s", s.settle_s);
    if (s.settle_s < 0) p["settle_s"].Fail("must be >= 0");
  }
  ReadTable(root["table"], s.table);
  ReadRobot(root["robot"], s.robot);
  ReadBin(root["bin"], s.bin);
  ReadCamera(root["camera"], s.camera);
  ReadLights(root["lights"], s.lights);
  ReadShadows(root["shadows"], s.shadows);
  ReadBricks(root["bricks"], s);
  ReadDistractors(root["distractors"], s.distractors);
  ReadEvents(root["events"], s);
  ReadCalibration(root["calibration"], s.calibration);

  // The placement region must lie on the table, clear of the bin.
  const YamlField region =
      root["bricks"]["region"].defined() ? root["bricks"]["region"] : root["bricks"];
  for (double x : s.region_x)
    for (double y : s.region_y)
      if (!OnTable(s.table, x, y, 0.01))
        (region.defined() ? region : root)
            .Fail("the brick placement region reaches outside the table");
  const Eigen::Vector2d half_bin = 0.5 * s.bin.size.head<2>();
  const bool overlap_x = s.region_x[1] > s.bin.centre.x() - half_bin.x() &&
                         s.region_x[0] < s.bin.centre.x() + half_bin.x();
  const bool overlap_y = s.region_y[1] > s.bin.centre.y() - half_bin.y() &&
                         s.region_y[0] < s.bin.centre.y() + half_bin.y();
  if (overlap_x && overlap_y)
    (region.defined() ? region : root).Fail("the brick placement region overlaps the bin");
  if (!OnTable(s.table, s.bin.centre.x(), s.bin.centre.y(), half_bin.maxCoeff()))
    root["bin"].Fail("the bin is not on the table");
  return s;
}

std::vector<std::string> SceneBrickSizes(const SceneSpec& scene) {
  std::vector<std::string> sizes;
  auto add = [&](const std::string& size) {
    if (std::find(sizes.begin(), sizes.end(), size) == sizes.end()) sizes.push_back(size);
  };
  for (const BrickGroup& g : scene.bricks)
    for (const std::string& s : g.sizes) add(s);
  for (const BrickEvent& e : scene.events) add(e.size);
  return sizes;
}

}  // namespace brickkit
