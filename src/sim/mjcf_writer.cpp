// WorldToMjcf: the generated MJCF of a world. Plain string building; every number is printed
// with enough digits that the same world always gives the same text.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "brickkit/camera_model.hpp"
#include "brickkit/charuco_board.hpp"
#include "brickkit/colour.hpp"
#include "brickkit/world.hpp"

namespace brickkit {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}
std::string Vec(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}
std::string Rgba(const Eigen::Vector3d& rgb, double a = 1) { return Vec(rgb) + " " + Num(a); }
std::string YawQuat(double yaw) {
  return Num(std::cos(0.5 * yaw)) + " 0 0 " + Num(std::sin(0.5 * yaw));
}

// Contact parameters of the recipe in reference/mujoco-2.2.2.md that holds a 2.3 g brick.
constexpr const char* kStiffContact =
    R"(condim="4" friction="1 0.005 0.0001" solref="0.004 1" solimp="0.99 0.999 0.001")";

void WriteBrickGeoms(std::ostringstream& x, const std::string& name, const BrickSize& s,
                     const std::string& colour) {
  x << "      <geom name=\"" << name << "\" class=\"brick\" type=\"box\" size=\""
    << Vec({0.5 * s.length, 0.5 * s.width, 0.5 * s.height}) << "\" mass=\"" << Num(s.mass)
    << "\" material=\"mat_" << colour << "\"/>\n";
  for (int i = 0; i < s.studs_l; ++i)
    for (int j = 0; j < s.studs_w; ++j) {
      const double sx = (i - 0.5 * (s.studs_l - 1)) * kStudPitch;
      const double sy = (j - 0.5 * (s.studs_w - 1)) * kStudPitch;
      x << "      <geom class=\"stud\" pos=\"" << Vec({sx, sy, 0.5 * s.height + 0.5 * kStudHeight})
        << "\" material=\"mat_" << colour << "\"/>\n";
    }
}

}  // namespace

std::string WorldToMjcf(const World& w) {
  const SceneSpec& s = w.scene;
  std::ostringstream x;
  x << "<mujoco model=\"brickkit_" << s.name << "_seed" << w.seed << "\">\n";
  x << "  <include file=\"panda.xml\"/>\n";
  x << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
  x << "  <option timestep=\"" << Num(s.timestep)
    << "\" integrator=\"implicit\" cone=\"elliptic\" impratio=\"10\"/>\n";
  x << "  <size njmax=\"1500\" nconmax=\"400\"/>\n";
  x << "  <statistic center=\"" << Vec({s.table.centre.x(), s.table.centre.y(), 0.3})
    << "\" extent=\"1.5\"/>\n";
  x << "  <visual>\n"
    << "    <global offwidth=\"" << s.camera.width * s.camera.supersample << "\" offheight=\""
    << s.camera.height * s.camera.supersample << "\"/>\n"
    << "    <quality shadowsize=\"2048\" offsamples=\"0\"/>\n"
    << "    <map znear=\"0.01\" zfar=\"4\" shadowclip=\"0.8\"/>\n"
    << "    <headlight ambient=\"" << Vec(Eigen::Vector3d::Constant(w.ambient))
    << "\" diffuse=\"0 0 0\" specular=\"0 0 0\"/>\n"
    << "  </visual>\n";

  // One material per palette colour: plastic for bricks, matte white for the table.
  x << "  <asset>\n";
  for (const NamedColour& c : Palette())
    x << "    <material name=\"mat_" << c.name << "\" rgba=\"" << Rgba(c.rgb)
      << "\" specular=\"0.35\" shininess=\"0.6\"/>\n";
  x << "    <material name=\"mat_table\" rgba=\"" << Rgba(ColourByName(s.table.colour).rgb)
    << "\" specular=\"0.15\" shininess=\"0.2\"/>\n"
    << "    <material name=\"mat_metal\" rgba=\"0.35 0.36 0.38 1\" specular=\"0.5\"/>\n"
    << "    <material name=\"mat_skin\" rgba=\"0.80 0.62 0.50 1\" specular=\"0.1\"/>\n"
    << "    <material name=\"mat_sleeve\" rgba=\"0.30 0.30 0.33 1\" specular=\"0.05\"/>\n"
    << "    <material name=\"mat_floor\" rgba=\"0.45 0.45 0.45 1\"/>\n";
  if (!s.calibration.board.empty())  // the board's image comes from the VFS (SimWorld)
    x << "    <texture name=\"charuco\" type=\"2d\" file=\"" << kBoardTextureFile << "\"/>\n"
      << "    <material name=\"mat_charuco\" texture=\"charuco\" specular=\"0.05\" "
         "shininess=\"0.1\"/>\n";
  x << "  </asset>\n";

  x << "  <default>\n"
    << "    <default class=\"brick\">\n"
    << "      <geom " << kStiffContact << " group=\"0\"/>\n"
    << "    </default>\n"
    << "    <default class=\"stud\">\n"
    << "      <geom type=\"cylinder\" size=\"" << Num(kStudRadius) << " " << Num(0.5 * kStudHeight)
    << "\" contype=\"0\" conaffinity=\"0\" mass=\"0\" group=\"1\"/>\n"
    << "    </default>\n"
    << "    <default class=\"fixture\">\n"
    << "      <geom " << kStiffContact << " group=\"0\"/>\n"
    << "    </default>\n"
    << "    <default class=\"visual_only\">\n"
    << "      <geom contype=\"0\" conaffinity=\"0\" group=\"2\"/>\n"
    << "    </default>\n"
    << "  </default>\n";

  x << "  <worldbody>\n";
  const Eigen::Vector3d table_c(s.table.centre.x(), s.table.centre.y(), 0);
  for (size_t i = 0; i < w.lights.size(); ++i) {
    const PlacedLight& l = w.lights[i];
    x << "    <light name=\"light" << i << "\" directional=\"true\" pos=\""
      << Vec(table_c - 2.0 * l.direction) << "\" dir=\"" << Vec(l.direction) << "\" diffuse=\""
      << Vec(l.diffuse) << "\" specular=\"" << Vec(0.3 * l.diffuse) << "\" castshadow=\""
      << (l.cast_shadow ? "true" : "false") << "\"/>\n";
  }

  // The table: top at z = 0, on four legs over a floor. Its top collides as a plane: MuJoCo
  // 2.2.2's box-box collider returns spurious deep contacts between a 2.3 g brick and a box
  // 70 times its size (seen: a resting brick launched at 60 m/s), while box-plane is exact.
  const double leg_h = 0.75;
  x << "    <geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" pos=\"0 0 " << Num(-leg_h)
    << "\" material=\"mat_floor\" contype=\"0\" conaffinity=\"0\"/>\n";
  x << "    <geom name=\"table_top\" type=\"plane\" class=\"fixture\" size=\""
    << Vec({0.5 * s.table.size.x(), 0.5 * s.table.size.y(), 0.1}) << "\" pos=\"" << Vec(table_c)
    << "\" material=\"mat_table\"/>\n";
  x << "    <geom name=\"table\" type=\"box\" class=\"visual_only\" size=\""
    << Vec({0.5 * s.table.size.x(), 0.5 * s.table.size.y(), 0.5 * s.table.thickness - 0.0005})
    << "\" pos=\"" << Vec(table_c - Eigen::Vector3d(0, 0, 0.5 * s.table.thickness + 0.0005))
    << "\" material=\"mat_table\"/>\n";
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d leg(table_c.x() + ((i & 1) ? 0.45 : -0.45) * s.table.size.x(),
                              table_c.y() + ((i & 2) ? 0.45 : -0.45) * s.table.size.y(),
                              -0.5 * (leg_h + s.table.thickness));
    x << "    <geom type=\"cylinder\" class=\"visual_only\" size=\"0.025 "
      << Num(0.5 * (leg_h - s.table.thickness)) << "\" pos=\"" << Vec(leg)
      << "\" material=\"mat_metal\"/>\n";
  }

  // The kit bin: a floor and four walls that bricks really fall between.
  {
    const BinSpec& b = s.bin;
    const Eigen::Vector3d h = 0.5 * b.size;
    const double t = 0.5 * b.wall;
    x << "    <body name=\"bin\" pos=\"" << Vec({b.centre.x(), b.centre.y(), 0}) << "\">\n";
    // The floor is tiled so that no box a brick lands on is much larger than the brick (see
    // the table above).
    const int nx = static_cast<int>(std::ceil(b.size.x() / 0.04)),
              ny = static_cast<int>(std::ceil(b.size.y() / 0.04));
    for (int i = 0; i < nx; ++i)
      for (int k = 0; k < ny; ++k) {
        const Eigen::Vector3d tile(h.x() / nx, h.y() / ny, t);
        const Eigen::Vector3d pos(-h.x() + (2 * i + 1) * tile.x(), -h.y() + (2 * k + 1) * tile.y(),
                                  t);
        x << "      <geom name=\"bin_floor_" << i << "_" << k
          << "\" type=\"box\" class=\"fixture\" size=\"" << Vec(tile) << "\" pos=\"" << Vec(pos)
          << "\" material=\"mat_" << b.colour << "\"/>\n";
      }
    const char* names[] = {"bin_wall_xp", "bin_wall_xn", "bin_wall_yp", "bin_wall_yn"};
    for (int i = 0; i < 4; ++i) {
      const double sign = (i % 2 == 0) ? 1 : -1;
      const bool along_y = i < 2;  // walls at +-x run along y
      const Eigen::Vector3d size =
          along_y ? Eigen::Vector3d(t, h.y(), h.z()) : Eigen::Vector3d(h.x() - b.wall, t, h.z());
      const Eigen::Vector3d pos = along_y ? Eigen::Vector3d(sign * (h.x() - t), 0, h.z())
                                          : Eigen::Vector3d(0, sign * (h.y() - t), h.z());
      x << "      <geom name=\"" << names[i] << "\" type=\"box\" class=\"fixture\" size=\""
        << Vec(size) << "\" pos=\"" << Vec(pos) << "\" material=\"mat_" << b.colour << "\"/>\n";
    }
    x << "    </body>\n";
  }

  // The overhead camera (MuJoCo cameras look along -z with y up: x = x_C, y = -y_C) and its
  // mounting, which casts shadows: a vertical pole beside the table and a boom.
  {
    const Eigen::Matrix3d R = w.X_BC.linear();
    const Eigen::Vector3d p = w.X_BC.translation();
    x << "    <camera name=\"overhead\" pos=\"" << Vec(p) << "\" xyaxes=\"" << Vec(R.col(0)) << " "
      << Vec(-R.col(1)) << "\" fovy=\"" << Num(s.camera.fovy_deg) << "\"/>\n";
    // A side view for videos of a run, from the front right of the robot.
    const Eigen::Isometry3d X_BS =
        OpticalLookAt({1.25, -0.95, 0.75}, {0.42, -0.12, 0.12}, Eigen::Vector3d::UnitZ());
    x << "    <camera name=\"side\" pos=\"" << Vec(X_BS.translation()) << "\" xyaxes=\""
      << Vec(X_BS.linear().col(0)) << " " << Vec(-X_BS.linear().col(1)) << "\" fovy=\"45\"/>\n";
    if (s.shadows.pole) {
      const Eigen::Vector3d nominal = s.camera.position;
      const Eigen::Vector3d foot(s.table.centre.x() + 0.5 * s.table.size.x() - 0.06,
                                 nominal.y() + 0.25, 0.0);
      const Eigen::Vector3d top(foot.x(), foot.y(), nominal.z() + 0.06);
      const Eigen::Vector3d over(nominal.x(), nominal.y(), nominal.z() + 0.06);
      x << "    <geom name=\"camera_pole\" type=\"capsule\" class=\"visual_only\" size=\"0.02\" "
        << "fromto=\"" << Vec(foot) << " " << Vec(top) << "\" material=\"mat_metal\"/>\n";
      x << "    <geom name=\"camera_boom\" type=\"capsule\" class=\"visual_only\" size=\"0.015\" "
        << "fromto=\"" << Vec(top) << " " << Vec(over) << "\" material=\"mat_metal\"/>\n";
      x << "    <geom name=\"camera_housing\" type=\"box\" class=\"visual_only\" "
        << "size=\"0.04 0.03 0.02\" pos=\"" << Vec(nominal + Eigen::Vector3d(0, 0, 0.035))
        << "\" material=\"mat_black\"/>\n";
    }
  }

  for (const PlacedBrick& b : w.bricks) {
    const Eigen::Vector3d p = b.position;
    x << "    <body name=\"brick_" << b.id << "\" pos=\"" << Vec(p) << "\" quat=\""
      << YawQuat(b.yaw) << "\">\n      <freejoint name=\"brick_" << b.id << "\"/>\n";
    WriteBrickGeoms(x, "brick_" + std::to_string(b.id), b.size, b.colour);
    x << "    </body>\n";
  }

  for (const PlacedDistractor& d : w.distractors) {
    const std::string name = "distractor_" + std::to_string(d.id);
    x << "    <body name=\"" << name << "\" pos=\"" << Vec(d.position) << "\" quat=\""
      << YawQuat(d.yaw) << "\">\n      <freejoint name=\"" << name << "\"/>\n";
    const double part_mass = d.mass / static_cast<double>(d.parts.size());
    for (size_t i = 0; i < d.parts.size(); ++i) {
      const Part& p = d.parts[i];
      const bool box = p.shape == Part::Shape::kBox;
      x << "      <geom name=\"" << name << "_" << i << "\" class=\"brick\" type=\""
        << (box ? "box" : "cylinder") << "\" size=\""
        << (box ? Vec(p.half) : Num(p.half.x()) + " " + Num(p.half.z())) << "\" pos=\""
        << Vec(p.offset) << "\" quat=\"" << YawQuat(p.yaw) << "\" mass=\"" << Num(part_mass)
        << "\" material=\"mat_" << d.colour << "\"/>\n";
    }
    x << "    </body>\n";
  }

  // The calibration board: a mocap body at the face's centre, at the first view's pose (the
  // simulator moves it to the others). The texture's columns run along x and its rows along
  // -y of the body, on the top face (checked by the calibration tests).
  if (!s.calibration.board.empty()) {
    const BoardSpec board = LoadBoardSpec(s.calibration.board);
    const Eigen::Isometry3d& X_BF = s.calibration.poses.at(0);
    const Eigen::Quaterniond q(X_BF.linear());
    const double t = s.calibration.thickness;
    x << "    <body name=\"calibration_board\" mocap=\"true\" pos=\"" << Vec(X_BF.translation())
      << "\" quat=\"" << Num(q.w()) << " " << Num(q.x()) << " " << Num(q.y()) << " " << Num(q.z())
      << "\">\n"
      << "      <geom name=\"calibration_board\" type=\"box\" class=\"visual_only\" size=\""
      << Vec({0.5 * board.width(), 0.5 * board.height(), 0.5 * t}) << "\" pos=\"0 0 "
      << Num(-0.5 * t) << "\" material=\"mat_charuco\"/>\n"
      << "    </body>\n";
  }

  // The forearm is a mocap body: the simulator can move it in and out of the cell.
  if (w.forearm) {
    const Forearm& f = *w.forearm;
    const Eigen::Vector3d d = (f.wrist - f.elbow);
    x << "    <body name=\"forearm\" mocap=\"true\" pos=\"" << Vec(f.elbow) << "\">\n"
      << "      <geom name=\"forearm\" type=\"capsule\" class=\"visual_only\" size=\""
      << Num(f.radius) << "\" fromto=\"0 0 0 " << Vec(0.55 * d) << "\" material=\"mat_sleeve\"/>\n"
      << "      <geom name=\"wrist\" type=\"capsule\" class=\"visual_only\" size=\""
      << Num(0.85 * f.radius) << "\" fromto=\"" << Vec(0.5 * d) << " " << Vec(d)
      << "\" material=\"mat_skin\"/>\n"
      << "      <geom name=\"hand\" type=\"ellipsoid\" class=\"visual_only\" size=\"0.05 0.045 "
         "0.018\" pos=\""
      << Vec(d + 0.05 * d.normalized()) << "\" material=\"mat_skin\"/>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

}  // namespace brickkit
