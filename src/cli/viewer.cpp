#include "cli/viewer.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "brickkit/errors.hpp"
#include "core/atomic_file.hpp"

#ifdef BRICKKIT_HAVE_GLFW
#include <GLFW/glfw3.h>
#endif

namespace brickkit::cli {

#ifndef BRICKKIT_HAVE_GLFW

void CheckViewerAvailable() {
  throw InputError(
      "--view: this brickkit was built without GLFW (install libglfw3-dev, tools/setup.sh, "
      "and rebuild)");
}
struct Viewer::Window {};
Viewer::Viewer(SimCell& cell, Options options) : cell_(cell), options_(std::move(options)) {
  CheckViewerAvailable();
}
Viewer::~Viewer() = default;
void Viewer::ShowImage(const cv::Mat&) {}
void Viewer::OnStep() {}
void Viewer::Finish() {}
void Viewer::Draw() {}

#else

namespace {

// GLFW is initialised once per process and never terminated before exit: a window may be
// opened again (tests) and terminating tears down the X connection.
bool InitGlfw(std::string* why) {
  static std::string error;
  static const bool ok = [] {
    glfwSetErrorCallback([](int, const char* text) { error = text; });
    return glfwInit() == GLFW_TRUE;
  }();
  if (!ok && why != nullptr) *why = error;
  return ok;
}

}  // namespace

void CheckViewerAvailable() {
  std::string why;
  ThrowUnless(InitGlfw(&why), "--view: cannot open a window (" + why +
                                  "); is DISPLAY set? (headless: run under xvfb-run)");
}

struct Viewer::Window {
  GLFWwindow* window = nullptr;
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjrContext context;
  int width = 0, height = 0;  // of each half
  cv::Mat image_rgb;          // the right half, bottom-up RGB as mjr_drawPixels wants it
  std::vector<unsigned char> pixels;
};

Viewer::Viewer(SimCell& cell, Options options)
    : cell_(cell), options_(std::move(options)), window_(std::make_unique<Window>()) {
  CheckViewerAvailable();
  const mjModel* m = cell.world().model();
  const CameraSpec& c = cell.world().world().scene.camera;
  Window& w = *window_;
  w.width = c.width;
  w.height = c.height;
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
  w.window = glfwCreateWindow(2 * w.width, w.height, "brickkit run", nullptr, nullptr);
  if (w.window == nullptr) throw InputError("--view: cannot open a window");
  glfwMakeContextCurrent(w.window);
  glfwSwapInterval(0);  // never wait for the display: the run sets the pace
  mjv_defaultScene(&w.scene);
  mjv_defaultCamera(&w.camera);
  mjv_defaultOption(&w.option);
  mjr_defaultContext(&w.context);
  mjv_makeScene(m, &w.scene, 4000);
  mjr_makeContext(m, &w.context, mjFONTSCALE_100);
  w.camera.type = mjCAMERA_FIXED;
  w.camera.fixedcamid = mj_name2id(m, mjOBJ_CAMERA, "side");
  w.image_rgb = cv::Mat(w.height, w.width, CV_8UC3, cv::Scalar(40, 40, 40));
  glfwMakeContextCurrent(nullptr);
  next_ = cell.world().time();
  // After whatever already watches the steps (a video recorder).
  previous_observer_ = cell_.step_observer();
  cell_.set_step_observer([this] {
    if (previous_observer_) previous_observer_();
    OnStep();
  });
  Draw();
}

Viewer::~Viewer() {
  try {
    Finish();
  } catch (const std::exception&) {  // a screenshot that cannot be written: already gone
  }
}

void Viewer::ShowImage(const cv::Mat& bgr) {
  if (finished_) return;
  cv::Mat resized, rgb;
  cv::resize(bgr, resized, {window_->width, window_->height});
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  cv::flip(rgb, window_->image_rgb, 0);
}

void Viewer::OnStep() {
  const double t = cell_.world().time();
  if (t + 1e-9 < next_) return;
  next_ = t + 1.0 / options_.fps;
  Draw();
}

void Viewer::Draw() {
  Window& w = *window_;
  if (glfwWindowShouldClose(w.window)) return;  // closed by the person: the run goes on
  SimWorld& sim = cell_.world();
  glfwMakeContextCurrent(w.window);
  mjr_setBuffer(mjFB_WINDOW, &w.context);
  const mjrRect left = {0, 0, w.width, w.height}, right = {w.width, 0, w.width, w.height};
  mjv_updateScene(sim.model(), sim.data(), &w.option, nullptr, &w.camera, mjCAT_ALL, &w.scene);
  mjr_render(left, &w.scene, &w.context);
  char stamp[48];
  std::snprintf(stamp, sizeof(stamp), "t = %.2f s", sim.time());
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, left, stamp, nullptr, &w.context);
  mjr_drawPixels(w.image_rgb.data, nullptr, right, &w.context);
  if (!options_.screenshot.empty()) {  // keep the newest frame: it is saved at Finish
    w.pixels.resize(static_cast<size_t>(2 * w.width) * w.height * 3);
    mjr_readPixels(w.pixels.data(), nullptr, {0, 0, 2 * w.width, w.height}, &w.context);
  }
  glfwSwapBuffers(w.window);
  glfwPollEvents();
  glfwMakeContextCurrent(nullptr);
}

void Viewer::Finish() {
  if (finished_) return;
  cell_.set_step_observer(previous_observer_);
  Draw();
  finished_ = true;
  Window& w = *window_;
  if (!options_.screenshot.empty() && !w.pixels.empty()) {
    const cv::Mat rgb(w.height, 2 * w.width, CV_8UC3, w.pixels.data());
    cv::Mat bgr;
    cv::flip(rgb, bgr, 0);
    cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
    PendingFile out(options_.screenshot);
    ThrowUnless(cv::imwrite(out.temp_path(), bgr),
                "--view-screenshot " + options_.screenshot + ": cannot write");
    out.Commit();
  }
  glfwMakeContextCurrent(w.window);
  mjr_freeContext(&w.context);
  mjv_freeScene(&w.scene);
  glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(w.window);
  w.window = nullptr;
}

#endif

}  // namespace brickkit::cli
