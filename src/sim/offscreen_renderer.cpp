#include "brickkit/offscreen_renderer.hpp"

#include <GL/osmesa.h>

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "brickkit/errors.hpp"
#include "brickkit/rng.hpp"

namespace brickkit {

struct OffscreenRenderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // the context's default framebuffer (unused by MuJoCo)
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjrContext render;
  std::vector<unsigned char> rgb;
  std::vector<float> depth;
};

OffscreenRenderer::OffscreenRenderer(const mjModel* model, int width, int height, int supersample)
    : gl_(std::make_unique<Gl>()), width_(width), height_(height), supersample_(supersample) {
  if (supersample < 1) throw BackendError("supersample must be at least 1");
  // The size rendered at.
  width *= supersample, height *= supersample;
  if (model->vis.global.offwidth < width || model->vis.global.offheight < height)
    throw BackendError("offscreen buffer of the model (" +
                       std::to_string(model->vis.global.offwidth) + "x" +
                       std::to_string(model->vis.global.offheight) + ") is smaller than " +
                       std::to_string(width) + "x" + std::to_string(height));
  gl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (gl_->context == nullptr) throw BackendError("OSMesa: cannot create a GL context");
  gl_->buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(gl_->context);
    throw BackendError("OSMesa: cannot make the GL context current");
  }
  mjv_defaultScene(&gl_->scene);
  mjv_defaultCamera(&gl_->camera);
  mjv_defaultOption(&gl_->option);
  mjr_defaultContext(&gl_->render);
  mjv_makeScene(model, &gl_->scene, 4000);
  mjr_makeContext(model, &gl_->render, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &gl_->render);
  if (gl_->render.currentBuffer != mjFB_OFFSCREEN)
    throw BackendError("MuJoCo: the offscreen framebuffer is not available");
  gl_->rgb.resize(static_cast<size_t>(width) * height * 3);
  gl_->depth.resize(static_cast<size_t>(width) * height);
}

OffscreenRenderer::~OffscreenRenderer() {
  // Another renderer's context may be current (a video recorder beside the camera): free the
  // GL objects in their own context.
  OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, width_ * supersample_,
                    height_ * supersample_);
  mjr_freeContext(&gl_->render);
  mjv_freeScene(&gl_->scene);
  OSMesaDestroyContext(gl_->context);
}

void OffscreenRenderer::Render(const mjModel* model, mjData* data, int camera_id, cv::Mat* bgr,
                               cv::Mat* depth) {
  const int w = width_ * supersample_, h = height_ * supersample_;  // rendered
  OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, w, h);
  gl_->camera.type = mjCAMERA_FIXED;
  gl_->camera.fixedcamid = camera_id;
  const mjrRect viewport = {0, 0, w, h};
  mjv_updateScene(model, data, &gl_->option, nullptr, &gl_->camera, mjCAT_ALL, &gl_->scene);
  mjr_setBuffer(mjFB_OFFSCREEN, &gl_->render);
  mjr_render(viewport, &gl_->scene, &gl_->render);
  mjr_readPixels(gl_->rgb.data(), depth ? gl_->depth.data() : nullptr, viewport, &gl_->render);

  // OpenGL rows run bottom-up: flip into the image convention while converting.
  const cv::Mat rgb(h, w, CV_8UC3, gl_->rgb.data());
  cv::Mat flipped, converted;
  cv::flip(rgb, flipped, 0);
  cv::cvtColor(flipped, supersample_ > 1 ? converted : *bgr, cv::COLOR_RGB2BGR);
  // Each pixel the mean of its block (INTER_AREA at a whole factor).
  if (supersample_ > 1) cv::resize(converted, *bgr, {width_, height_}, 0, 0, cv::INTER_AREA);
  if (depth != nullptr) {
    // Window depth d in [0, 1] to distance along the optical axis.
    const double extent = model->stat.extent;
    const double near = model->vis.map.znear * extent, far = model->vis.map.zfar * extent;
    const cv::Mat d(h, w, CV_32FC1, gl_->depth.data());
    cv::Mat metric(h, w, CV_32FC1);
    for (int r = 0; r < h; ++r) {
      const float* src = d.ptr<float>(h - 1 - r);
      float* dst = metric.ptr<float>(r);
      for (int c = 0; c < w; ++c)
        dst[c] = static_cast<float>(near / (1.0 - src[c] * (1.0 - near / far)));
    }
    if (supersample_ > 1) {
      cv::resize(metric, *depth, {width_, height_}, 0, 0, cv::INTER_AREA);
    } else {
      *depth = metric;
    }
  }
}

void AddImageNoise(cv::Mat& bgr, double sigma, uint64_t seed) {
  if (sigma <= 0) return;
  Rng rng(seed);
  for (int r = 0; r < bgr.rows; ++r) {
    unsigned char* p = bgr.ptr<unsigned char>(r);
    for (int c = 0; c < bgr.cols * bgr.channels(); ++c)
      p[c] = cv::saturate_cast<unsigned char>(p[c] + sigma * rng.Normal());
  }
}

}  // namespace brickkit
