// brickkit run --view under a real X server (Xvfb): the window shows the cell as MuJoCo draws
// it, arm included, beside the overhead camera's annotated frame.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::RunBrickkit;
using testing::SourcePath;

// An X server of its own: Xvfb picks a free display and tells it through a pipe.
class Xvfb {
 public:
  Xvfb() {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      const int null = open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      const std::string fd = std::to_string(fds[1]);
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1600x1200x24", "-nolisten",
             "tcp", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    std::string text;
    char c;
    while (read(fds[0], &c, 1) == 1 && c != '\n') text += c;
    close(fds[0]);
    if (!text.empty()) display_ = ":" + text;
  }
  ~Xvfb() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

const std::string kRun = "run --scene " + SourcePath("scenes/demo1_simple.yaml") + " --red 1";

TEST(Viewer, BadViewArgumentsExitTwoNamingThem) {
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {" --view-screenshot /tmp/x.png", "--view-screenshot: needs --view"},
      {" --view --view-screenshot /tmp/x.jpg", "must be a .png file"},
      {" --view --view-screenshot /nonexistent/x.png", "/nonexistent"},
      {" --view --backend franka", "--view: the viewer watches the simulated cell only"},
  };
  for (const Case& c : cases) {
    const auto r = RunBrickkit(kRun + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

#ifndef BRICKKIT_HAVE_GLFW

TEST(Viewer, WithoutGlfwViewExitsTwoAndSaysSo) {
  const auto r = RunBrickkit(kRun + " --view");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("built without GLFW"), std::string::npos) << r.output;
}

#else

TEST(Viewer, WithoutADisplayViewExitsTwoBeforeAnythingMoves) {
  const auto r = RunBrickkit(kRun + " --view", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cannot open a window"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("pick 1"), std::string::npos) << r.output;
}

TEST(Viewer, TheScreenshotShowsTheArmAndTheAnnotatedCameraImage) {
  Xvfb x;
  ASSERT_FALSE(x.display().empty()) << "Xvfb did not start (tools/setup.sh installs xvfb)";
  const auto dir = testing::TempDir("viewer");
  const std::string shot = (dir / "view.png").string();
  const auto r = RunBrickkit(kRun + " --seed 32 --view --view-screenshot " + shot + " --frames " +
                                 (dir / "frames").string(),
                             "DISPLAY=" + x.display());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat screenshot = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_EQ(screenshot.cols, 1280);
  ASSERT_EQ(screenshot.rows, 480);
  const cv::Mat cell = screenshot(cv::Rect(0, 0, 640, 480));
  const cv::Mat camera = screenshot(cv::Rect(640, 0, 640, 480));

  // The right half is the last annotated frame of the run (the controller saved it too).
  std::vector<std::filesystem::path> frames;
  for (const auto& e : std::filesystem::directory_iterator(dir / "frames"))
    frames.push_back(e.path());
  ASSERT_FALSE(frames.empty());
  std::sort(frames.begin(), frames.end());
  const cv::Mat last = cv::imread(frames.back().string(), cv::IMREAD_COLOR);
  EXPECT_LT(MeanAbsDiff(camera, last), 1.0);

  // The left half is the side camera's view of the cell, with the arm at rest as the run left
  // it. The same view rendered offscreen with and without the arm tells which pixels are the
  // arm's; there the window must show the arm, not what is behind it.
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  SimWorld sim(GenerateWorld(spec, 32));
  sim.Settle();
  OffscreenRenderer renderer(sim.model(), 640, 480);
  const int side = mj_name2id(sim.model(), mjOBJ_CAMERA, "side");
  cv::Mat with_arm, without_arm;
  renderer.Render(sim.model(), sim.data(), side, &with_arm);
  mjModel* m = sim.mutable_model();
  for (int g = 0; g < m->ngeom; ++g) {
    const char* body = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[g]);
    if (body != nullptr && std::string(body).rfind("panda", 0) == 0) m->geom_group[g] = 5;
  }
  renderer.Render(sim.model(), sim.data(), side, &without_arm);
  cv::Mat diff, arm_mask;
  cv::absdiff(with_arm, without_arm, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  cv::threshold(diff, arm_mask, 40, 255, cv::THRESH_BINARY);
  cv::erode(arm_mask, arm_mask, cv::Mat(), {-1, -1}, 2);  // away from the arm's edges
  const int arm_pixels = cv::countNonZero(arm_mask);
  ASSERT_GT(arm_pixels, 3000) << "the arm is not in the side camera's view";
  int like_arm = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      if (!arm_mask.at<uchar>(v, u)) continue;
      const cv::Vec3i s = cell.at<cv::Vec3b>(v, u), a = with_arm.at<cv::Vec3b>(v, u),
                      b = without_arm.at<cv::Vec3b>(v, u);
      like_arm += cv::norm(s - a, cv::NORM_L1) < cv::norm(s - b, cv::NORM_L1);
    }
  std::printf(
      "viewer: %d arm pixels, %.1f%% of them show the arm; cell view differs from the "
      "offscreen render by %.2f levels\n",
      arm_pixels, 100.0 * like_arm / arm_pixels, MeanAbsDiff(cell, with_arm));
  EXPECT_GT(like_arm, 0.9 * arm_pixels);
  EXPECT_LT(MeanAbsDiff(cell, with_arm), 8.0);
  EXPECT_GT(MeanAbsDiff(cell, without_arm), MeanAbsDiff(cell, with_arm));
}

#endif

}  // namespace
}  // namespace brickkit
