#include "brickkit/truth.hpp"

#include <cmath>

namespace brickkit {

namespace {

// Whether the camera sees point p_B on the given body: the first geom a ray from the camera
// centre meets belongs to that body, at (about) the point's distance.
bool Sees(const SimWorld& sim, const CameraModel& camera, const Eigen::Vector3d& p_B, int body) {
  const std::optional<Eigen::Vector2d> px = camera.Project(p_B);
  if (!px || px->x() < 0 || px->y() < 0 || px->x() >= camera.width || px->y() >= camera.height)
    return false;
  const Eigen::Vector3d origin = camera.X_BC.translation();
  const Eigen::Vector3d ray = p_B - origin;
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 0, 0, 0};  // the groups the camera renders
  int geom = -1;
  const mjtNum distance =
      mj_ray(sim.model(), sim.data(), origin.data(), ray.data(), groups, 1, -1, &geom);
  if (geom < 0 || sim.model()->geom_bodyid[geom] != body) return false;
  return distance * ray.norm() > ray.norm() - 0.003;  // nothing in front of the face
}

double WrapPi(double yaw) {
  double y = std::fmod(yaw, M_PI);
  return y < 0 ? y + M_PI : y;
}

bool InsideBin(const BinSpec& bin, const Eigen::Vector3d& p) {
  const Eigen::Vector2d d = (p.head<2>() - bin.centre).cwiseAbs();
  return d.x() < 0.5 * bin.size.x() - bin.wall && d.y() < 0.5 * bin.size.y() - bin.wall &&
         p.z() > -0.01 && p.z() < bin.size.z() + 0.05;
}

}  // namespace

std::vector<BrickTruth> BrickTruths(const SimWorld& sim) {
  const CameraModel camera = sim.camera();
  std::vector<BrickTruth> out;
  for (const PlacedBrick& b : sim.world().bricks) {
    if (!sim.dropped(b.id)) continue;
    const SimWorld::BrickState s = sim.brick(b.id);
    BrickTruth t;
    t.id = b.id;
    t.colour = b.colour;
    t.size = b.size.name;
    t.dims = {b.size.length, b.size.width, b.size.height};
    t.centre = s.pose.translation();
    const Eigen::Matrix3d R = s.pose.linear();
    t.yaw = WrapPi(std::atan2(R(1, 0), R(0, 0)));
    const Eigen::Vector3d top = s.pose * Eigen::Vector3d(0, 0, 0.5 * b.size.height);
    if (const auto px = camera.Project(top)) {
      t.u = px->x();
      t.v = px->y();
    }
    int seen = 0;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) {
        const Eigen::Vector3d p(0.35 * i * b.size.length, 0.35 * j * b.size.width,
                                0.5 * b.size.height);
        seen += Sees(sim, camera, s.pose * p, sim.brick_body(b.id)) ? 1 : 0;
      }
    t.visible_fraction = seen / 9.0;
    t.visible = t.visible_fraction >= kVisibleFraction - 1e-9;
    t.in_bin = InsideBin(sim.world().scene.bin, t.centre);
    out.push_back(t);
  }
  return out;
}

std::map<std::string, int> BinContents(const SimWorld& sim) {
  std::map<std::string, int> bin;
  for (const BrickTruth& t : BrickTruths(sim))
    if (t.in_bin) ++bin[t.colour];
  return bin;
}

nlohmann::json TruthJson(const SimWorld& sim) {
  const CameraModel c = sim.camera();
  nlohmann::json camera = {{"width", c.width}, {"height", c.height}, {"fx", c.fx},
                           {"fy", c.fy},       {"cx", c.cx},         {"cy", c.cy}};
  std::vector<double> X;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) X.push_back(c.X_BC.matrix()(r, k));
  camera["X_BC"] = X;

  nlohmann::json bricks = nlohmann::json::array();
  for (const BrickTruth& t : BrickTruths(sim)) {
    bricks.push_back({{"id", t.id},
                      {"colour", t.colour},
                      {"size", {t.dims.x(), t.dims.y(), t.dims.z()}},
                      {"size_name", t.size},
                      {"x", t.centre.x()},
                      {"y", t.centre.y()},
                      {"z", t.centre.z()},
                      {"yaw", t.yaw},
                      {"u", t.u},
                      {"v", t.v},
                      {"visible", t.visible},
                      {"visible_fraction", t.visible_fraction},
                      {"in_bin", t.in_bin}});
  }
  nlohmann::json distractors = nlohmann::json::array();
  const mjData* d = sim.data();
  for (const PlacedDistractor& p : sim.world().distractors) {
    const int body = sim.distractor_body(p.id);
    const Eigen::Vector3d pos = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body);
    double top = 0;
    for (const Part& part : p.parts) top = std::max(top, part.offset.z() + part.half.z());
    const auto px = c.Project(pos + Eigen::Vector3d(0, 0, top));
    distractors.push_back({{"id", p.id},
                           {"kind", p.kind},
                           {"colour", p.colour},
                           {"x", pos.x()},
                           {"y", pos.y()},
                           {"u", px ? px->x() : -1},
                           {"v", px ? px->y() : -1}});
  }
  return {{"scene", sim.world().scene.name},
          {"seed", sim.world().seed},
          {"camera", camera},
          {"bricks", bricks},
          {"distractors", distractors}};
}

}  // namespace brickkit
