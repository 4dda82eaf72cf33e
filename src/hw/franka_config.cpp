#include "brickkit/franka_config.hpp"

#include <filesystem>

#include "brickkit/errors.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {
namespace {

template <std::size_t N>
std::array<double, N> PositiveList(const YamlField& parent, const std::string& key) {
  const YamlField f = parent.RequireField(key);
  const std::vector<double> v = f.AsDoubles(N);
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    if (!(v[i] > 0)) f.Fail("element " + std::to_string(i) + " must be > 0");
    out[i] = v[i];
  }
  return out;
}

template <std::size_t N>
void CheckOrdered(const YamlField& upper, const std::array<double, N>& lo,
                  const std::array<double, N>& hi, const std::string& lower_name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (hi[i] < lo[i]) {
      upper.Fail("element " + std::to_string(i) + " (" + std::to_string(hi[i]) + ") is below " +
                 lower_name + "'s (" + std::to_string(lo[i]) + ")");
    }
  }
}

double InRange(const YamlField& parent, const std::string& key, double fallback, double lo,
               double hi, bool lo_open, const char* unit) {
  const YamlField f = parent[key];
  if (!f.defined()) return fallback;
  const double v = f.AsDouble();
  if (v > hi || v < lo || (lo_open && v == lo)) {
    f.Fail("must be in " + std::string(lo_open ? "(" : "[") + std::to_string(lo) + ", " +
           std::to_string(hi) + "] " + unit + ", got " + std::to_string(v));
  }
  return v;
}

std::string Resolve(const std::string& config_path, const std::string& relative) {
  if (relative.empty() || std::filesystem::path(relative).is_absolute()) return relative;
  return (std::filesystem::path(config_path).parent_path() / relative).string();
}

}  // namespace

FrankaConfig LoadFrankaConfig(const std::string& path) {
  const YamlField root = YamlField::LoadFile(path);
  root.ExpectMap({"robot_ip", "realtime", "collision", "gripper", "motion", "camera"});
  FrankaConfig c;
  c.source = path;

  const YamlField ip = root.RequireField("robot_ip");
  c.robot_ip = ip.AsString();
  if (c.robot_ip.empty() || c.robot_ip.find_first_of(" \t/") != std::string::npos) {
    ip.Fail("expected an IP address or hostname, got '" + c.robot_ip + "'");
  }
  const std::string realtime = root.GetString("realtime", "enforce");
  if (realtime != "enforce" && realtime != "ignore") {
    root["realtime"].Fail("expected 'enforce' or 'ignore', got '" + realtime + "'");
  }
  c.realtime_enforce = realtime == "enforce";

  const YamlField collision = root.RequireField("collision");
  collision.ExpectMap({"lower_torque", "upper_torque", "lower_force", "upper_force"});
  CollisionThresholds& t = c.collision;
  t.lower_torque = PositiveList<7>(collision, "lower_torque");
  t.upper_torque = PositiveList<7>(collision, "upper_torque");
  t.lower_force = PositiveList<6>(collision, "lower_force");
  t.upper_force = PositiveList<6>(collision, "upper_force");
  CheckOrdered(collision["upper_torque"], t.lower_torque, t.upper_torque, "lower_torque");
  CheckOrdered(collision["upper_force"], t.lower_force, t.upper_force, "lower_force");

  const YamlField gripper = root["gripper"];
  if (gripper.defined()) {
    gripper.ExpectMap({"grasp_force", "max_force", "speed", "epsilon_inner", "epsilon_outer"});
    c.max_grasp_force = InRange(gripper, "max_force", c.max_grasp_force, 0, 140, true, "N");
    c.grasp_force = InRange(gripper, "grasp_force", c.grasp_force, 0, c.max_grasp_force, true,
                            "N (up to gripper.max_force)");
    c.gripper_speed = InRange(gripper, "speed", c.gripper_speed, 0, 0.2, true, "m/s");
    c.epsilon_inner = InRange(gripper, "epsilon_inner", c.epsilon_inner, 0, 0.08, false, "m");
    c.epsilon_outer = InRange(gripper, "epsilon_outer", c.epsilon_outer, 0, 0.08, false, "m");
  }

  const YamlField motion = root["motion"];
  if (motion.defined()) {
    motion.ExpectMap({"timeout_margin", "start_tolerance", "limit_rate", "cutoff_frequency",
                      "automatic_error_recovery"});
    c.timeout_margin_s = InRange(motion, "timeout_margin", c.timeout_margin_s, 0, 60, true, "s");
    c.start_tolerance = InRange(motion, "start_tolerance", c.start_tolerance, 0, 0.1, true, "rad");
    c.limit_rate = motion.GetBool("limit_rate", c.limit_rate);
    c.cutoff_frequency =
        InRange(motion, "cutoff_frequency", c.cutoff_frequency, 10, 1000, false, "Hz");
    c.automatic_error_recovery =
        motion.GetBool("automatic_error_recovery", c.automatic_error_recovery);
  }

  const YamlField camera = root["camera"];
  if (camera.defined()) {
    camera.ExpectMap({"source", "camera_file"});
    c.camera_source = camera.RequireField("source").AsString();
    c.camera_file = Resolve(path, camera.RequireField("camera_file").AsString());
    // A relative image folder or video file is relative to the configuration, like the camera
    // file; a device index or URL is kept as written.
    const std::string resolved = Resolve(path, c.camera_source);
    if (std::filesystem::exists(resolved)) c.camera_source = resolved;
  }
  return c;
}

}  // namespace brickkit
