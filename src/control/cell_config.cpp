#include "brickkit/cell_config.hpp"

#include <algorithm>
#include <cmath>

#include "brickkit/brick_family.hpp"
#include "brickkit/errors.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {

CellConfig LoadCellConfig(const std::string& path) {
  const YamlField root = YamlField::LoadFile(path);
  root.ExpectMap({"safety", "grasp", "behaviour"});
  CellConfig c;
  const YamlField s = root.RequireField("safety");
  s.ExpectMap({"grasp_force_n", "max_tcp_speed", "cobot_tcp_speed", "clearance_z", "hazard_height",
               "hazard_min_area"});
  auto positive = [](const YamlField& parent, const char* key, double lo, double hi) {
    const YamlField f = parent.RequireField(key);
    const double v = f.AsDouble();
    if (!(v >= lo && v <= hi))
      f.Fail("must be within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  };
  auto count = [](const YamlField& parent, const char* key, int lo, int hi) {
    const YamlField f = parent.RequireField(key);
    const double v = f.AsDouble();
    if (!(v >= lo && v <= hi && v == std::floor(v)))
      f.Fail("must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
    return static_cast<int>(v);
  };
  c.grasp_force = positive(s, "grasp_force_n", 1, 70);
  c.max_tcp_speed = positive(s, "max_tcp_speed", 0.01, 1.7);
  c.cobot_tcp_speed = positive(s, "cobot_tcp_speed", 0.01, 0.25);
  c.clearance_z = positive(s, "clearance_z", 0.08, 0.5);
  c.hazard_height = positive(s, "hazard_height", 0.015, 0.5);
  c.hazard_min_area = positive(s, "hazard_min_area", 1e-4, 0.1);
  if (const YamlField g = root["grasp"]; g.defined()) {
    g.ExpectMap({"speed", "epsilon_inner", "epsilon_outer", "max_attempts"});
    if (g["speed"].defined()) c.grasp_speed = positive(g, "speed", 0.01, 0.2);
    if (g["epsilon_inner"].defined()) c.epsilon_inner = positive(g, "epsilon_inner", 0, 0.02);
    if (g["epsilon_outer"].defined()) c.epsilon_outer = positive(g, "epsilon_outer", 0, 0.02);
    if (g["max_attempts"].defined()) c.max_attempts = count(g, "max_attempts", 1, 10);
  }
  if (const YamlField b = root["behaviour"]; b.defined()) {
    b.ExpectMap({"strategy", "wait_s", "bin_capacity", "min_score", "reconnect_attempts", "stock"});
    c.strategy = b.GetString("strategy", c.strategy);
    if (c.strategy != "leftmost" && c.strategy != "nearest")
      b["strategy"].Fail("must be leftmost or nearest");
    if (b["wait_s"].defined()) c.wait_s = positive(b, "wait_s", 0, 3600);
    if (b["bin_capacity"].defined()) c.bin_capacity = count(b, "bin_capacity", 1, 200);
    if (b["min_score"].defined()) c.min_score = positive(b, "min_score", 0, 1);
    if (b["reconnect_attempts"].defined())
      c.reconnect_attempts = count(b, "reconnect_attempts", 0, 10);
    if (const YamlField stock = b["stock"]; stock.defined())
      for (const YamlField& item : stock.Items()) {
        const std::string name = item.AsString();
        try {
          BrickSizeByName(name);
        } catch (const InputError& e) {
          item.Fail(e.what());
        }
        if (std::find(c.stock.begin(), c.stock.end(), name) == c.stock.end())
          c.stock.push_back(name);
      }
  }
  return c;
}

void ApplyLayout(const SceneSpec& scene, CellConfig* c) {
  const Eigen::Vector2d t_lo = scene.table.centre - 0.5 * scene.table.size;
  const Eigen::Vector2d t_hi = scene.table.centre + 0.5 * scene.table.size;
  c->fence_min = Eigen::Vector2d(scene.region_x[0] - 0.03, scene.region_y[0] - 0.03).cwiseMax(t_lo);
  c->fence_max = Eigen::Vector2d(scene.region_x[1] + 0.03, scene.region_y[1] + 0.03).cwiseMin(t_hi);
  c->bin_centre = scene.bin.centre;
  c->bin_inner_half = 0.5 * scene.bin.size.head<2>() - Eigen::Vector2d::Constant(scene.bin.wall);
  c->bin_floor_z = scene.bin.wall;
  c->bin_top_z = scene.bin.size.z();
  c->home_q = scene.robot.q;
  c->stock = SceneBrickSizes(scene);
}

}  // namespace brickkit
