// Perception results for people and programs: the detect JSON of DESIGN.md and an annotated
// image (outlines, brick axes, labels).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "brickkit/perception.hpp"

namespace brickkit::perception {

// {"width", "height", "elapsed_ms", "detections": [...], "rejected": [...]}; the world
// fields (x, y, yaw, length, width) only for bricks with a pose.
nlohmann::json ToJson(const DetectionResult& result, int width, int height, double elapsed_ms);

// Where Annotate puts each brick's label (one per brick, in order): inside the image and,
// while there is room, overlapping no other label, beside the brick or further out.
std::vector<cv::Rect> LabelRects(const DetectionResult& result, cv::Size image);

// Draws the crop, every brick's rectangle, long and short axes and a label onto bgr.
void Annotate(cv::Mat& bgr, const DetectionResult& result);

}  // namespace brickkit::perception
