// The recording of `brickkit run --record` on its own (no simulator): frames come back bit for
// bit, the recording is whole or absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "brickkit/errors.hpp"
#include "brickkit/recording.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

namespace fs = std::filesystem;

Frame NoisyFrame(uint64_t seed) {
  Frame f;
  f.camera = CameraModel::FromFovy(64, 48, 42, Eigen::Isometry3d::Identity());
  f.bgr.create(48, 64, CV_8UC3);
  f.depth.create(48, 64, CV_32FC1);
  cv::RNG rng(seed);
  rng.fill(f.bgr, cv::RNG::UNIFORM, 0, 256);
  rng.fill(f.depth, cv::RNG::UNIFORM, 0.5, 1.2);  // metres, full float precision
  f.timestamp_s = 1.25;
  return f;
}

TEST(Recording, FramesComeBackBitForBitAndTheRecordingAppearsOnlyWhenFinished) {
  const fs::path dir = testing::TempDir("recording") / "rec";
  const Frame frame = NoisyFrame(7);
  {
    Recorder recorder(dir.string(), CellConfig{}, false, "sim", {{"seed", 7}});
    recorder.OnFrame("perceive", frame, JointVector::Zero(), nullptr);
    recorder.OnHazard(false);
    EXPECT_FALSE(fs::exists(dir));  // nothing at DIR until the end
    EXPECT_TRUE(fs::exists(dir.string() + ".tmp"));
    recorder.Finish({{"exit_code", 0}});
  }
  EXPECT_FALSE(fs::exists(dir.string() + ".tmp"));
  ASSERT_TRUE(fs::exists(dir / "manifest.json"));
  const cv::Mat bgr = cv::imread((dir / "frames/000000.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat depth =
      cv::imread((dir / "frames/000000_depth.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  ASSERT_EQ(depth.type(), CV_32FC1);
  EXPECT_EQ(cv::norm(bgr, frame.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(depth, frame.depth, cv::NORM_INF), 0);
  const CameraModel camera = LoadCameraModel((dir / "camera.yaml").string());
  EXPECT_DOUBLE_EQ(camera.fx, frame.camera.fx);
  std::ifstream decisions(dir / "decisions.jsonl");
  const nlohmann::json line = nlohmann::json::parse(decisions);
  EXPECT_EQ(line["kind"], "hazard");
  EXPECT_EQ(line["frame"], 0);
}

TEST(Recording, AnUnfinishedRecordingLeavesNothingAndANonRecordingIsNotReplaced) {
  const fs::path root = testing::TempDir("recording_unfinished");
  {
    Recorder recorder((root / "rec").string(), CellConfig{}, false, "sim", {});
    recorder.OnFrame("perceive", NoisyFrame(8), JointVector::Zero(), nullptr);
  }  // a run that threw: no Finish
  EXPECT_FALSE(fs::exists(root / "rec"));
  EXPECT_FALSE(fs::exists(root / "rec.tmp"));
  fs::create_directories(root / "photos");
  std::ofstream(root / "photos" / "keep.png") << "x";
  try {
    Recorder recorder((root / "photos").string(), CellConfig{}, false, "sim", {});
    FAIL() << "a folder that is not a recording was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a recording"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(root / "photos" / "keep.png"));
}

TEST(Recording, TheCellRoundTripsThroughJson) {
  CellConfig cell;
  cell.strategy = "nearest";
  cell.min_score = 0.55;
  cell.fence_min = {0.1, -0.2};
  cell.home_q = {0, 1, 2, 3, 4, 5, 6};
  const CellConfig back = CellFromJson(CellToJson(cell), "test");
  EXPECT_EQ(back.strategy, "nearest");
  EXPECT_DOUBLE_EQ(back.min_score, 0.55);
  EXPECT_EQ(back.fence_min, cell.fence_min);
  EXPECT_EQ(back.home_q, cell.home_q);
  nlohmann::json bad = CellToJson(cell);
  bad.erase("min_score");
  EXPECT_THROW(
      {
        try {
          CellFromJson(bad, "m.json: cell");
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("m.json: cell: missing field 'min_score'"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
}

}  // namespace
}  // namespace brickkit
