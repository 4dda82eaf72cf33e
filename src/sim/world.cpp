#include "brickkit/world.hpp"

#include <algorithm>
#include <cmath>

#include "brickkit/camera_model.hpp"
#include "brickkit/colour.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/rng.hpp"

namespace brickkit {

namespace {

constexpr double kTouchGap = 0.0004;  // m between bricks that are meant to touch
constexpr int kPlacementTries = 400;

double Deg(double d) { return d * M_PI / 180.0; }
double Draw(Rng& rng, const Range& r) { return rng.Uniform(r[0], r[1]); }
int DrawCount(Rng& rng, const Range& r) {
  return rng.UniformInt(static_cast<int>(r[0]), static_cast<int>(r[1]));
}

// A footprint on the table, in a unit's frame: a rectangle centred at (x, y), turned by yaw.
struct Footprint {
  Eigen::Vector2d centre;
  Eigen::Vector2d half;
  double yaw = 0;
};

// What is placed as one: a lone brick or distractor, or a cluster of touching bricks.
struct Unit {
  std::vector<Footprint> members;
  std::vector<int> brick_ids;  // for bricks: index into World::bricks, per member
  int distractor = -1;         // for a distractor: index into World::distractors
  double radius = 0;
};

double BoundingRadius(const std::vector<Footprint>& members) {
  double r = 0;
  for (const Footprint& f : members) r = std::max(r, f.centre.norm() + f.half.norm());
  return r;
}

// Lays out a cluster of touching bricks, all with the same yaw, each sharing an edge with an
// earlier one. Offsets are in the cluster's frame and then centred.
std::vector<Footprint> ClusterLayout(const std::vector<BrickSize>& sizes, Rng& rng) {
  std::vector<Footprint> out = {{{0, 0}, {0.5 * sizes[0].length, 0.5 * sizes[0].width}, 0}};
  for (size_t k = 1; k < sizes.size(); ++k) {
    const Eigen::Vector2d half(0.5 * sizes[k].length, 0.5 * sizes[k].width);
    for (int attempt = 0; attempt < 100; ++attempt) {
      const Footprint& base = out[rng.UniformInt(0, static_cast<int>(out.size()) - 1)];
      const int side = rng.UniformInt(0, 3);
      const double sign = (side % 2 == 0) ? 1.0 : -1.0;
      Eigen::Vector2d c = base.centre;
      if (side < 2) {  // along the long side: share part of the long edge
        c.y() += sign * (base.half.y() + half.y() + kTouchGap);
        // Share at least 60% of the shorter long edge.
        const double slide =
            std::max(0.0, base.half.x() + half.x() - 1.2 * std::min(base.half.x(), half.x()));
        c.x() += rng.Uniform(-slide, slide);
      } else {  // end to end
        c.x() += sign * (base.half.x() + half.x() + kTouchGap);
        c.y() += rng.Uniform(-0.5, 0.5) * std::abs(base.half.y() - half.y());
      }
      bool clear = true;
      for (const Footprint& f : out) {
        const Eigen::Vector2d d = (f.centre - c).cwiseAbs();
        clear = clear && (d.x() >= f.half.x() + half.x() + 0.5 * kTouchGap ||
                          d.y() >= f.half.y() + half.y() + 0.5 * kTouchGap);
      }
      if (clear) {
        out.push_back({c, half, 0});
        break;
      }
    }
    if (out.size() != k + 1) {  // crowded: put it end to end after the member reaching furthest
      const Footprint* far = &out[0];
      for (const Footprint& f : out)
        if (f.centre.x() + f.half.x() > far->centre.x() + far->half.x()) far = &f;
      out.push_back(
          {{far->centre.x() + far->half.x() + half.x() + kTouchGap, far->centre.y()}, half, 0});
    }
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Footprint& f : out) mean += f.centre;
  mean /= static_cast<double>(out.size());
  for (Footprint& f : out) f.centre -= mean;
  return out;
}

bool CircleClearOfRect(const Eigen::Vector2d& c, double r, const Eigen::Vector2d& rect_centre,
                       const Eigen::Vector2d& rect_half) {
  const Eigen::Vector2d d = ((c - rect_centre).cwiseAbs() - rect_half).cwiseMax(0.0);
  return d.norm() > r;
}

std::vector<Part> ShapeParts(const std::string& kind) {
  const BrickSize& b = BrickSizeByName("2x4");
  const Eigen::Vector3d half(0.5 * b.length, 0.5 * b.width, 0.5 * b.height);
  const double z = half.z();
  std::vector<Part> parts = {{Part::Shape::kBox, half, {0, 0, z}, 0}};
  // The second brick stands across the first: at its end for an L, at its middle for a T.
  const double x = kind == "L" ? half.x() - half.y() : 0.0;
  parts.push_back({Part::Shape::kBox, half, {x, half.y() + half.x(), z}, M_PI / 2});
  return parts;
}

}  // namespace

Eigen::Vector3d ColourOfTemperature(double kelvin) {
  // Black-body chromaticity in sRGB (brightest channel 1), tabulated every 500 K.
  static const double table[][4] = {
      {1500, 1.000, 0.427, 0.000}, {2000, 1.000, 0.541, 0.071},  {2500, 1.000, 0.633, 0.282},
      {3000, 1.000, 0.706, 0.420}, {3500, 1.000, 0.767, 0.538},  {4000, 1.000, 0.820, 0.639},
      {4500, 1.000, 0.867, 0.728}, {5000, 1.000, 0.894, 0.808},  {5500, 1.000, 0.925, 0.878},
      {6000, 1.000, 0.953, 0.937}, {6500, 1.000, 0.976, 0.992},  {7000, 0.961, 0.953, 1.000},
      {8000, 0.890, 0.914, 1.000}, {10000, 0.788, 0.855, 1.000}, {12000, 0.733, 0.812, 1.000}};
  constexpr int n = sizeof(table) / sizeof(table[0]);
  kelvin = std::clamp(kelvin, table[0][0], table[n - 1][0]);
  int i = 0;
  while (i < n - 2 && table[i + 1][0] < kelvin) ++i;
  const double t = (kelvin - table[i][0]) / (table[i + 1][0] - table[i][0]);
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) c[k] = (1 - t) * table[i][k + 1] + t * table[i + 1][k + 1];
  return c / c.maxCoeff();
}

World GenerateWorld(const SceneSpec& spec, uint64_t seed) {
  World w;
  w.scene = spec;
  w.seed = seed;
  Rng root(seed);
  // Independent streams, so that a change in one part of the scene does not reshuffle others.
  Rng rng_light = root.Fork(), rng_camera = root.Fork(), rng_bricks = root.Fork(),
      rng_place = root.Fork(), rng_distract = root.Fork(), rng_arm = root.Fork();

  // Lights.
  const LightSpec& ls = spec.lights;
  const int n_lights = DrawCount(rng_light, ls.count);
  for (int i = 0; i < n_lights; ++i) {
    const double el = Deg(Draw(rng_light, ls.elevation_deg));
    const double az = Deg(Draw(rng_light, ls.azimuth_deg));
    PlacedLight l;
    l.direction =
        -Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    // The intensity is the total of all lights: more lights means softer, not brighter.
    l.diffuse = Draw(rng_light, ls.intensity) / n_lights *
                ColourOfTemperature(Draw(rng_light, ls.temperature_k));
    l.cast_shadow = ls.shadows;
    w.lights.push_back(l);
  }
  w.ambient = Draw(rng_light, ls.ambient);

  // Camera, with its mounting jitter.
  const CameraSpec& cs = spec.camera;
  // The robot at the bottom of the image: image up is +x of B.
  Eigen::Isometry3d X_BC = OpticalLookAt(cs.position, cs.look_at, Eigen::Vector3d::UnitX());
  const double j = cs.jitter_position, ja = Deg(cs.jitter_angle_deg);
  X_BC.translation() += Eigen::Vector3d(rng_camera.Uniform(-j, j), rng_camera.Uniform(-j, j),
                                        rng_camera.Uniform(-j, j));
  const Eigen::Vector3d dr(rng_camera.Uniform(-ja, ja), rng_camera.Uniform(-ja, ja),
                           rng_camera.Uniform(-ja, ja));
  if (dr.norm() > 0)
    X_BC.linear() =
        X_BC.linear() * Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix();
  w.X_BC = X_BC;
  w.noise_sigma = Draw(rng_camera, cs.noise_sigma);

  // The kit bricks: colours and sizes from the groups.
  for (const BrickGroup& g : spec.bricks) {
    const int n = DrawCount(rng_bricks, g.count);
    for (int i = 0; i < n; ++i) {
      PlacedBrick b;
      b.id = static_cast<int>(w.bricks.size());
      b.colour = g.colour;
      b.size =
          BrickSizeByName(g.sizes[rng_bricks.UniformInt(0, static_cast<int>(g.sizes.size()) - 1)]);
      w.bricks.push_back(b);
    }
  }

  // Units: clusters of touching bricks first, then lone bricks, then distractors.
  std::vector<Unit> units;
  std::vector<bool> used(w.bricks.size(), false);
  const int n_clusters = DrawCount(rng_bricks, spec.clusters.count);
  for (int c = 0; c < n_clusters; ++c) {
    const int want = DrawCount(rng_bricks, spec.clusters.size);
    std::vector<int> free;
    for (size_t i = 0; i < w.bricks.size(); ++i)
      if (!used[i]) free.push_back(static_cast<int>(i));
    if (free.size() < 2) break;
    std::vector<int> members = {free[rng_bricks.UniformInt(0, static_cast<int>(free.size()) - 1)]};
    for (int i : free) {
      if (static_cast<int>(members.size()) >= want) break;
      if (i == members[0]) continue;
      if (spec.clusters.same_colour && w.bricks[i].colour != w.bricks[members[0]].colour) continue;
      members.push_back(i);
    }
    if (members.size() < 2) continue;
    std::vector<BrickSize> sizes;
    for (int i : members) sizes.push_back(w.bricks[i].size);
    Unit u;
    u.members = ClusterLayout(sizes, rng_bricks);
    u.brick_ids = members;
    for (int i : members) {
      used[i] = true;
      w.bricks[i].cluster = c;
    }
    units.push_back(u);
  }
  for (size_t i = 0; i < w.bricks.size(); ++i) {
    if (used[i]) continue;
    const BrickSize& s = w.bricks[i].size;
    units.push_back({{{{0, 0}, {0.5 * s.length, 0.5 * s.width}, 0}}, {static_cast<int>(i)}, -1, 0});
  }

  // Distractors.
  const DistractorSpec& ds = spec.distractors;
  auto add_distractor = [&](PlacedDistractor d, Eigen::Vector2d half) {
    d.id = static_cast<int>(w.distractors.size());
    w.distractors.push_back(d);
    units.push_back({{{{0, 0}, half, 0}}, {}, d.id, 0});
  };
  const int n_dbricks = DrawCount(rng_distract, ds.bricks);
  for (int i = 0; i < n_dbricks; ++i) {
    const BrickSize& s =
        BrickFamily()[rng_distract.UniformInt(0, static_cast<int>(BrickFamily().size()) - 1)];
    PlacedDistractor d;
    d.kind = "brick";
    d.colour =
        ds.brick_colours[rng_distract.UniformInt(0, static_cast<int>(ds.brick_colours.size()) - 1)];
    const Eigen::Vector3d half(0.5 * s.length, 0.5 * s.width, 0.5 * s.height);
    d.parts = {{Part::Shape::kBox, half, {0, 0, half.z()}, 0}};
    d.mass = s.mass;
    add_distractor(d, half.head<2>());
  }
  const int n_cyl = DrawCount(rng_distract, ds.cylinders);
  for (int i = 0; i < n_cyl; ++i) {
    static const char* colours[] = {"light_grey", "black", "yellow", "white", "green"};
    PlacedDistractor d;
    d.kind = "cylinder";
    d.colour = colours[rng_distract.UniformInt(0, 4)];
    const double r = rng_distract.Uniform(0.008, 0.02),
                 hh = 0.5 * rng_distract.Uniform(0.012, 0.05);
    d.parts = {{Part::Shape::kCylinder, {r, r, hh}, {0, 0, hh}, 0}};
    d.mass = 1000 * M_PI * r * r * 2 * hh * 0.5;
    add_distractor(d, {r, r});
  }
  const int n_tools = DrawCount(rng_distract, ds.tools);
  for (int i = 0; i < n_tools; ++i) {
    static const char* colours[] = {"black", "orange", "red", "yellow", "blue"};
    PlacedDistractor d;
    d.kind = "tool";
    d.colour = colours[rng_distract.UniformInt(0, 4)];
    const Eigen::Vector3d half(0.5 * rng_distract.Uniform(0.10, 0.16),
                               0.5 * rng_distract.Uniform(0.016, 0.026),
                               0.5 * rng_distract.Uniform(0.012, 0.02));
    d.parts = {{Part::Shape::kBox, half, {0, 0, half.z()}, 0}};
    d.mass = 0.05;
    add_distractor(d, half.head<2>());
  }
  const int n_shapes = DrawCount(rng_distract, ds.shapes);
  for (int i = 0; i < n_shapes; ++i) {
    PlacedDistractor d;
    d.kind = rng_distract.Bernoulli(0.5) ? "L" : "T";
    d.colour =
        ds.shape_colours[rng_distract.UniformInt(0, static_cast<int>(ds.shape_colours.size()) - 1)];
    d.parts = ShapeParts(d.kind);
    d.mass = 2 * BrickSizeByName("2x4").mass;
    // Its bounding box, centred on the body origin for placement.
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (const Part& p : d.parts) {
      const Eigen::Vector2d h = std::abs(std::sin(p.yaw)) > 0.5
                                    ? Eigen::Vector2d(p.half.y(), p.half.x())
                                    : p.half.head<2>();
      lo = lo.cwiseMin(p.offset.head<2>() - h);
      hi = hi.cwiseMax(p.offset.head<2>() + h);
    }
    const Eigen::Vector2d mid = 0.5 * (lo + hi);
    for (Part& p : d.parts) p.offset.head<2>() -= mid;
    add_distractor(d, 0.5 * (hi - lo));
  }

  // Place the units, largest first, by rejection sampling in the region.
  for (Unit& u : units) u.radius = BoundingRadius(u.members);
  std::stable_sort(units.begin(), units.end(),
                   [](const Unit& a, const Unit& b) { return a.radius > b.radius; });
  struct Placed {
    Eigen::Vector2d c;
    double r;
  };
  std::vector<Placed> placed;
  const Eigen::Vector2d bin_half = 0.5 * spec.bin.size.head<2>();
  for (const Unit& u : units) {
    bool ok = false;
    for (int attempt = 0; attempt < kPlacementTries && !ok; ++attempt) {
      const Eigen::Vector2d c(rng_place.Uniform(spec.region_x[0], spec.region_x[1]),
                              rng_place.Uniform(spec.region_y[0], spec.region_y[1]));
      const double yaw = rng_place.Uniform(0, M_PI);
      ok = CircleClearOfRect(c, u.radius + spec.min_gap, spec.bin.centre, bin_half);
      for (const Placed& p : placed) ok = ok && (c - p.c).norm() >= u.radius + p.r + spec.min_gap;
      if (!ok) continue;
      placed.push_back({c, u.radius});
      const Eigen::Rotation2Dd R(yaw);
      for (size_t m = 0; m < u.members.size(); ++m) {
        const Eigen::Vector2d p = c + R * u.members[m].centre;
        if (u.distractor >= 0) {
          PlacedDistractor& d = w.distractors[u.distractor];
          d.position = {p.x(), p.y(), 0.0005};
          d.yaw = yaw;
        } else {
          PlacedBrick& b = w.bricks[u.brick_ids[m]];
          b.position = {p.x(), p.y(), 0.5 * b.size.height + 0.0005};
          b.yaw = std::fmod(yaw + u.members[m].yaw, M_PI);
        }
      }
    }
    if (!ok)
      throw InputError(spec.file + ":" + std::to_string(spec.bricks_line) + ": cannot place " +
                       std::to_string(units.size()) +
                       " bricks and objects in the region with min_gap " +
                       std::to_string(spec.min_gap) + " m (seed " + std::to_string(seed) +
                       "): the counts are impossible for this region");
  }

  // Bricks a person drops later wait out of sight and out of reach, on the plane of the
  // table top behind the robot.
  for (const BrickEvent& e : spec.events) {
    PlacedBrick b;
    b.id = static_cast<int>(w.bricks.size());
    b.colour = e.colour;
    b.size = BrickSizeByName(e.size);
    b.drop_time_s = e.time_s;
    b.drop_xy = e.xy;
    b.yaw = Deg(e.yaw_deg);
    b.position = {-1.0 - 0.05 * b.id, 0.8, 0.5 * b.size.height + 0.0005};
    w.bricks.push_back(b);
  }

  // A person's forearm reaching in from the +y side of the table.
  if (rng_arm.Bernoulli(spec.shadows.forearm_probability)) {
    Forearm f;
    f.wrist = {rng_arm.Uniform(spec.region_x[0], spec.region_x[1]),
               rng_arm.Uniform(spec.region_y[0], spec.region_y[1]), rng_arm.Uniform(0.10, 0.22)};
    f.elbow = f.wrist + Eigen::Vector3d(rng_arm.Uniform(-0.08, 0.08), 0.26, 0.06);
    f.radius = rng_arm.Uniform(0.03, 0.04);
    f.leave_time_s =
        rng_arm.Uniform(spec.shadows.forearm_leave_s[0], spec.shadows.forearm_leave_s[1]);
    w.forearm = f;
  }
  return w;
}

}  // namespace brickkit
