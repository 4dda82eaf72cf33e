#include "perception/output.hpp"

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

void Annotate(cv::Mat& bgr, const DetectionResult& result) {
  cv::rectangle(bgr, result.crop, {200, 200, 200}, 1);
  for (const Brick& b : result.bricks) {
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
    char label[96];
    std::snprintf(label, sizeof label, "%s %s%.2f", b.colour.c_str(),
                  b.size.empty() ? "" : (b.size + " ").c_str(), b.score);
    cv::putText(bgr, label, centre + cv::Point2d(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0},
                3, cv::LINE_AA);
    cv::putText(bgr, label, centre + cv::Point2d(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.4, c, 1,
                cv::LINE_AA);
  }
  for (const Rejection& r : result.rejected) {
    cv::drawMarker(bgr, cv::Point2d(r.u, r.v), {128, 128, 128}, cv::MARKER_TILTED_CROSS, 8, 1);
  }
}

}  // namespace brickkit::perception
