#include "perception/output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace brickkit::perception {

namespace {

double Round(double v, double digits) {
  const double s = std::pow(10.0, digits);
  return std::round(v * s) / s;
}

cv::Scalar DrawColour(const std::string& colour) {
  if (colour == "red") return {0, 255, 255};  // yellow outline on red bricks
  if (colour == "blue") return {0, 255, 0};   // green outline on blue bricks
  return {255, 255, 255};
}

}  // namespace

nlohmann::json ToJson(const DetectionResult& result, int width, int height, double elapsed_ms) {
  nlohmann::json out;
  out["width"] = width;
  out["height"] = height;
  out["elapsed_ms"] = Round(elapsed_ms, 3);
  nlohmann::json dets = nlohmann::json::array();
  for (const Brick& b : result.bricks) {
    nlohmann::json d;
    d["colour"] = b.colour;
    d["u"] = Round(b.u, 2);
    d["v"] = Round(b.v, 2);
    d["length_px"] = Round(b.length_px, 2);
    d["width_px"] = Round(b.width_px, 2);
    d["angle_deg"] = Round(b.angle_deg, 2);
    d["score"] = Round(b.score, 3);
    d["graspable"] = b.graspable;
    if (!b.note.empty()) d["note"] = b.note;
    if (b.has_pose) {
      d["x"] = Round(b.centre_B.x(), 5);
      d["y"] = Round(b.centre_B.y(), 5);
      d["z"] = Round(b.centre_B.z(), 5);
      d["yaw"] = Round(b.yaw, 4);
      d["length"] = Round(b.length, 5);
      d["width"] = Round(b.width, 5);
      if (!b.size.empty()) d["size"] = b.size;
    }
    dets.push_back(d);
  }
  out["detections"] = dets;
  nlohmann::json rej = nlohmann::json::array();
  for (const Rejection& r : result.rejected) {
    rej.push_back({{"colour", r.colour},
                   {"u", Round(r.u, 1)},
                   {"v", Round(r.v, 1)},
                   {"area_px", Round(r.area_px, 0)},
                   {"reason", r.reason}});
  }
  out["rejected"] = rej;
  return out;
}

namespace {

constexpr double kFontScale = 0.4;
constexpr int kOutline = 3;  // thickness of the dark outline under the text

std::string LabelText(const Brick& b) {
  char label[96];
  std::snprintf(label, sizeof label, "%s %s%.2f", b.colour.c_str(),
                b.size.empty() ? "" : (b.size + " ").c_str(), b.score);
  return label;
}

}  // namespace

std::vector<cv::Rect> LabelRects(const DetectionResult& result, cv::Size image) {
  std::vector<cv::Rect> placed;
  for (const Brick& b : result.bricks) {
    int baseline = 0;
    const cv::Size text =
        cv::getTextSize(LabelText(b), cv::FONT_HERSHEY_SIMPLEX, kFontScale, kOutline, &baseline);
    // The box the drawn text covers, outline included.
    const cv::Size size(std::min(text.width + kOutline, image.width),
                        std::min(text.height + baseline + kOutline, image.height));
    auto inside = [&](cv::Point tl) {
      tl.x = std::clamp(tl.x, 0, image.width - size.width);
      tl.y = std::clamp(tl.y, 0, image.height - size.height);
      return cv::Rect(tl, size);
    };
    auto free = [&](const cv::Rect& r) {
      for (const cv::Rect& q : placed) {
        if ((r & q).area() > 0) return false;
      }
      return true;
    };
    // Beside the centre first (up right, as before), then on rings further out; a label that
    // finds no free place keeps the first one (it then overlaps: the image is full of labels).
    const cv::Point c(cvRound(b.u), cvRound(b.v));
    cv::Rect chosen = inside({c.x + 4, c.y - 4 - size.height});
    bool found = free(chosen);
    for (int ring = 0; !found && ring < 40; ++ring) {
      const int d = 4 + ring * (size.height / 2 + 1);
      const cv::Point offsets[] = {{d, -d - size.height},
                                   {d, d},
                                   {-d - size.width, -d - size.height},
                                   {-d - size.width, d},
                                   {-size.width / 2, -d - size.height},
                                   {-size.width / 2, d},
                                   {d, -size.height / 2},
                                   {-d - size.width, -size.height / 2}};
      for (const cv::Point& o : offsets) {
        const cv::Rect r = inside(c + o);
        if (free(r)) {
          chosen = r, found = true;
          break;
        }
      }
    }
    placed.push_back(chosen);
  }
  return placed;
}

void Annotate(cv::Mat& bgr, const DetectionResult& result) {
  cv::rectangle(bgr, result.crop, {200, 200, 200}, 1);
  const std::vector<cv::Rect> labels = LabelRects(result, bgr.size());
  for (size_t i = 0; i < result.bricks.size(); ++i) {
    const Brick& b = result.bricks[i];
    const cv::Scalar c = DrawColour(b.colour);
    std::vector<cv::Point> poly;
    for (const auto& p : b.corners_px) poly.emplace_back(cvRound(p.x()), cvRound(p.y()));
    cv::polylines(bgr, poly, true, c, b.graspable ? 2 : 1, cv::LINE_AA);
    // The brick's axes: long axis (the gripper closes across it) and short axis.
    const double a = b.angle_deg * M_PI / 180.0;
    const cv::Point2d centre(b.u, b.v);
    const cv::Point2d long_axis(std::cos(a) * 0.5 * b.length_px, std::sin(a) * 0.5 * b.length_px);
    const cv::Point2d short_axis(-std::sin(a) * 0.5 * b.width_px, std::cos(a) * 0.5 * b.width_px);
    cv::line(bgr, centre - long_axis, centre + long_axis, {255, 0, 255}, 1, cv::LINE_AA);
    cv::line(bgr, centre - short_axis, centre + short_axis, {255, 255, 0}, 1, cv::LINE_AA);
    cv::circle(bgr, centre, 2, c, cv::FILLED);
  }
  // Labels last, so that no outline crosses them; one moved away from its brick is tied to it
  // by a thin line.
  for (size_t i = 0; i < result.bricks.size(); ++i) {
    const Brick& b = result.bricks[i];
    const cv::Rect& r = labels[i];
    const cv::Point2d centre(b.u, b.v);
    const cv::Point2d near(std::clamp(b.u, double(r.x), double(r.br().x)),
                           std::clamp(b.v, double(r.y), double(r.br().y)));
    if (cv::norm(near - centre) > 12) cv::line(bgr, centre, near, {160, 160, 160}, 1, cv::LINE_AA);
    int baseline = 0;
    const std::string text = LabelText(b);
    cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, kFontScale, kOutline, &baseline);
    const cv::Point origin(r.x + kOutline / 2, r.br().y - baseline - kOutline / 2);
    const cv::Scalar c = DrawColour(b.colour);
    cv::putText(bgr, text, origin, cv::FONT_HERSHEY_SIMPLEX, kFontScale, {0, 0, 0}, kOutline,
                cv::LINE_AA);
    cv::putText(bgr, text, origin, cv::FONT_HERSHEY_SIMPLEX, kFontScale, c, 1, cv::LINE_AA);
  }
  for (const Rejection& r : result.rejected) {
    cv::drawMarker(bgr, cv::Point2d(r.u, r.v), {128, 128, 128}, cv::MARKER_TILTED_CROSS, 8, 1);
  }
}

}  // namespace brickkit::perception
