// The headless overhead camera: real OSMesa rendering, compared against the world's truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "brickkit/truth.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

struct Rendered {
  cv::Mat bgr, depth;
};

Rendered Render(SimWorld& sim) {
  OffscreenRenderer renderer(sim.model(), sim.camera().width, sim.camera().height);
  Rendered r;
  renderer.Render(sim.model(), sim.data(), sim.camera_id(), &r.bgr, &r.depth);
  return r;
}

bool LooksLike(const std::string& colour, const cv::Vec3b& bgr) {
  const int b = bgr[0], g = bgr[1], r = bgr[2];
  if (colour == "red") return r > g + 50 && r > b + 50;
  if (colour == "blue") return b > r + 40 && b > g + 10;
  return false;
}

TEST(Render, ImageHasTheSceneResolutionAndIsNotBlank) {
  SimWorld sim(GenerateWorld(LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml")), 1));
  sim.Settle();
  const Rendered r = Render(sim);
  EXPECT_EQ(r.bgr.cols, 640);
  EXPECT_EQ(r.bgr.rows, 480);
  EXPECT_EQ(r.bgr.type(), CV_8UC3);
  cv::Scalar mean, stddev;
  cv::meanStdDev(r.bgr, mean, stddev);
  EXPECT_GT(mean[0], 120);  // mostly white table
  EXPECT_GT(stddev[0], 5);  // with something on it
}

// The projected top-face centre of every visible brick lands on a pixel of its colour, and
// the depth there is the camera's distance to the top face: the camera model, the renderer
// and the truth agree.
TEST(Render, VisibleBrickCentresLieOnPixelsOfTheirColour) {
  int checked = 0;
  for (const char* name : {"demo1_simple", "demo2_shapes", "demo3_clutter", "lighting"}) {
    for (uint64_t seed = 10; seed < 13; ++seed) {
      SceneSpec spec = LoadSceneSpec(SourcePath(std::string("scenes/") + name + ".yaml"));
      spec.camera.noise_sigma = {0, 0};
      SimWorld sim(GenerateWorld(spec, seed));
      sim.Settle();
      const Rendered r = Render(sim);
      const CameraModel camera = sim.camera();
      for (const BrickTruth& t : BrickTruths(sim)) {
        if (!t.visible || t.visible_fraction < 1.0) continue;
        SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed) + " brick " +
                     std::to_string(t.id));
        const int u = static_cast<int>(std::floor(t.u)), v = static_cast<int>(std::floor(t.v));
        ASSERT_TRUE(u >= 0 && v >= 0 && u < r.bgr.cols && v < r.bgr.rows);
        // The top face centre of a brick sits between studs: the pixel is the brick's plastic.
        EXPECT_TRUE(LooksLike(t.colour, r.bgr.at<cv::Vec3b>(v, u)))
            << t.colour << " brick at (" << u << ", " << v << ") is " << r.bgr.at<cv::Vec3b>(v, u);
        const Eigen::Vector3d top = t.centre + Eigen::Vector3d(0, 0, 0.5 * t.dims.z());
        const double expected = (camera.X_BC.inverse() * top).z();
        EXPECT_NEAR(r.depth.at<float>(v, u), expected, 0.003);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 60);
}

// Where MuJoCo's camera puts a point: black discs on a white plane, flat-lit and without
// multisampling, straight below and off to the sides of a camera looking down; each disc's
// darkness centroid is where CameraModel::FromFovy projects its centre, to a tenth of a pixel
// (the principal point is ((W - 1)/2, (H - 1)/2), not (W/2, H/2), in pixel-centre terms).
TEST(Render, FromFovyProjectsWhereMujocoDraws) {
  const char* xml = R"(<mujoco><visual><global offwidth="640" offheight="480"/>
    <headlight ambient="1 1 1" diffuse="0 0 0" specular="0 0 0"/><quality offsamples="0"/>
    </visual><worldbody><geom type="plane" size="2 2 0.1" rgba="1 1 1 1"/>
    <geom type="cylinder" pos="0 0 0.001" size="0.03 0.001" rgba="0 0 0 1"/>
    <geom type="cylinder" pos="0.2 0.1 0.001" size="0.03 0.001" rgba="0 0 0 1"/>
    <geom type="cylinder" pos="-0.17 -0.13 0.001" size="0.03 0.001" rgba="0 0 0 1"/>
    <camera name="down" pos="0 0 1" fovy="42"/></worldbody></mujoco>)";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  ASSERT_EQ(mj_makeEmptyFileVFS(&vfs, "discs.xml", static_cast<int>(std::strlen(xml))), 0);
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "discs.xml")], xml, std::strlen(xml));
  char error[512] = "";
  mjModel* model = mj_loadXML("discs.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  ASSERT_NE(model, nullptr) << error;
  mjData* data = mj_makeData(model);
  mj_forward(model, data);
  cv::Mat bgr, grey;
  {
    OffscreenRenderer renderer(model, 640, 480);
    renderer.Render(model, data, 0, &bgr);
  }
  mj_deleteData(data);
  mj_deleteModel(model);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  // MuJoCo's camera frame: x right, y up, looking along -z; the optical frame flips y and z.
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(0, 0, 1);
  X_BC.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const CameraModel camera = CameraModel::FromFovy(640, 480, 42, X_BC);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0.002), Eigen::Vector3d(0.2, 0.1, 0.002),
                                   Eigen::Vector3d(-0.17, -0.13, 0.002)}) {
    const Eigen::Vector2d px = *camera.Project(p);
    double s = 0, su = 0, sv = 0;
    for (int v = int(px.y()) - 40; v <= int(px.y()) + 40; ++v) {
      for (int u = int(px.x()) - 40; u <= int(px.x()) + 40; ++u) {
        const double w = 255 - grey.at<uint8_t>(v, u);
        s += w, su += w * u, sv += w * v;
      }
    }
    ASSERT_GT(s, 255 * 1000) << "no disc near " << px.transpose();
    EXPECT_NEAR(su / s, px.x(), 0.1) << p.transpose();
    EXPECT_NEAR(sv / s, px.y(), 0.1) << p.transpose();
  }
}

// With supersampling each pixel is the mean of its block of samples, as a sensor's pixel
// integrates the light over its area: the image keeps the camera's size and its overall
// colour, and a brick's outline is drawn with pixels between brick and table (the share each
// side covers) where one sample a pixel draws mostly one or the other.
TEST(Render, SupersampledPixelsAverageTheirBlock) {
  SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  spec.camera.noise_sigma = {0, 0};
  auto render = [&](int samples) {
    spec.camera.supersample = samples;
    SimWorld sim(GenerateWorld(spec, 3));
    sim.Settle();
    OffscreenRenderer renderer(sim.model(), sim.camera().width, sim.camera().height, samples);
    Rendered r;
    renderer.Render(sim.model(), sim.data(), sim.camera_id(), &r.bgr, &r.depth);
    return r;
  };
  const Rendered one = render(1), four = render(4);
  ASSERT_EQ(four.bgr.size(), one.bgr.size());
  ASSERT_EQ(four.depth.size(), one.depth.size());
  EXPECT_EQ(four.bgr.type(), CV_8UC3);
  EXPECT_EQ(four.depth.type(), CV_32FC1);
  const cv::Scalar mean_one = cv::mean(one.bgr), mean_four = cv::mean(four.bgr);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean_four[c], mean_one[c], 1.0) << "channel " << c;
  // Pixels of a brick's outline: red or blue in part, neither the brick's colour nor white.
  auto mixed = [](const cv::Mat& bgr) {
    int n = 0;
    for (int y = 0; y < bgr.rows; ++y) {
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        const int r = p[2], g = p[1], b = p[0];
        const int spread = std::max({r, g, b}) - std::min({r, g, b});
        n += spread > 40 && spread < 110 && std::min({r, g, b}) > 60;
      }
    }
    return n;
  };
  const int edges_one = mixed(one.bgr), edges_four = mixed(four.bgr);
  EXPECT_GE(edges_four, 40);  // 69 on this scene, 0 with one sample a pixel
  EXPECT_GT(edges_four, 4 * edges_one) << edges_one << " mixed pixels with one sample a pixel";
  // Depth: block means stay between the nearest and farthest surfaces seen.
  double lo_one, hi_one, lo_four, hi_four;
  cv::minMaxLoc(one.depth, &lo_one, &hi_one);
  cv::minMaxLoc(four.depth, &lo_four, &hi_four);
  EXPECT_GE(lo_four, lo_one - 1e-3);
  EXPECT_LE(hi_four, hi_one + 1e-3);
}

TEST(Render, SameSeedSameBytesOtherSeedDifferent) {
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/regression.yaml"));
  auto render = [&](uint64_t seed) {
    SimWorld sim(GenerateWorld(spec, seed));
    sim.Settle();
    Rendered r = Render(sim);
    AddImageNoise(r.bgr, sim.world().noise_sigma, seed);
    return r.bgr;
  };
  const cv::Mat a = render(5), b = render(5), c = render(6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 1000);
}

TEST(Render, AForearmOverABrickHidesItInTheTruth) {
  SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  World w = GenerateWorld(spec, 4);
  const Eigen::Vector3d target = w.bricks[0].position;
  w.forearm = Forearm{target + Eigen::Vector3d(0, 0.25, 0.2),
                      target + Eigen::Vector3d(0, -0.02, 0.12), 0.04};
  SimWorld sim(w);
  sim.Settle();
  const std::vector<BrickTruth> truth = BrickTruths(sim);
  EXPECT_FALSE(truth[0].visible);
  EXPECT_LT(truth[0].visible_fraction, 0.5);
  const Rendered r = Render(sim);
  EXPECT_FALSE(LooksLike(truth[0].colour, r.bgr.at<cv::Vec3b>(static_cast<int>(truth[0].v),
                                                              static_cast<int>(truth[0].u))));
  // The others are still seen.
  for (size_t i = 1; i < truth.size(); ++i) EXPECT_TRUE(truth[i].visible) << "brick " << i;
}

TEST(Render, NoiseIsSeededAndHasTheRequestedSpread) {
  cv::Mat flat(200, 200, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat a = flat.clone(), b = flat.clone();
  AddImageNoise(a, 3.0, 9);
  AddImageNoise(b, 3.0, 9);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_NEAR(stddev[0], 3.0, 0.15);
  EXPECT_NEAR(mean[0], 128, 0.2);
}

}  // namespace
}  // namespace brickkit
