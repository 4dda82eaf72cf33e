// OpenCvCamera on real files written here: a folder of images and a short video.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "brickkit/errors.hpp"
#include "brickkit/opencv_camera.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

CameraModel SmallCamera() {
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() << 0.5, 0, 1.0;
  X_BC.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;  // looking down
  return CameraModel::FromFovy(64, 48, 45, X_BC);
}

std::string WriteCameraFile(const std::filesystem::path& dir) {
  const std::string path = (dir / "CAMERA.yaml").string();
  SaveCameraModel(SmallCamera(), path);
  return path;
}

cv::Mat Solid(int w, int h, const cv::Scalar& bgr) { return cv::Mat(h, w, CV_8UC3, bgr); }

TEST(HwCamera, FolderOfImagesInNameOrderThenEnd) {
  const auto dir = testing::TempDir("hw_camera_folder");
  const auto images = dir / "images";
  std::filesystem::create_directories(images);
  ASSERT_TRUE(cv::imwrite((images / "b.png").string(), Solid(64, 48, {0, 255, 0})));
  ASSERT_TRUE(cv::imwrite((images / "a.png").string(), Solid(64, 48, {255, 0, 0})));
  ASSERT_TRUE(cv::imwrite((images / "c.png").string(), Solid(64, 48, {0, 0, 255})));
  std::ofstream(images / "notes.txt") << "not an image\n";
  const std::string camera_file = WriteCameraFile(dir);

  OpenCvCamera cam(images.string(), camera_file);
  EXPECT_EQ(cam.kind(), OpenCvCamera::SourceKind::kImageFolder);
  EXPECT_NEAR(cam.model().fy, SmallCamera().fy, 1e-9);
  const cv::Vec3b expected[] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};  // a, b, c
  double last_time = -1;
  for (const cv::Vec3b& bgr : expected) {
    const Frame f = cam.Capture();
    ASSERT_EQ(f.bgr.type(), CV_8UC3);
    EXPECT_EQ(f.bgr.cols, 64);
    EXPECT_EQ(f.bgr.rows, 48);
    EXPECT_EQ(f.bgr.at<cv::Vec3b>(10, 10), bgr);
    EXPECT_TRUE(f.camera.X_BC.isApprox(SmallCamera().X_BC));
    EXPECT_GE(f.timestamp_s, last_time);
    last_time = f.timestamp_s;
  }
  try {
    cam.Capture();
    FAIL() << "expected the end of the folder";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("end of the image folder after 3 images"),
              std::string::npos)
        << e.what();
  }
}

TEST(HwCamera, ImageSizeMustMatchTheCameraFile) {
  const auto dir = testing::TempDir("hw_camera_size");
  const auto images = dir / "images";
  std::filesystem::create_directories(images);
  const std::string image = (images / "small.png").string();
  ASSERT_TRUE(cv::imwrite(image, Solid(32, 24, {1, 2, 3})));
  const std::string camera_file = WriteCameraFile(dir);
  OpenCvCamera cam(images.string(), camera_file);
  try {
    cam.Capture();
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(image), std::string::npos) << m;
    EXPECT_NE(m.find(camera_file), std::string::npos) << m;
    EXPECT_NE(m.find("32x24"), std::string::npos) << m;
    EXPECT_NE(m.find("64x48"), std::string::npos) << m;
  }
}

TEST(HwCamera, BadSourcesAndCameraFiles) {
  const auto dir = testing::TempDir("hw_camera_bad");
  const std::string camera_file = WriteCameraFile(dir);
  EXPECT_THROW(OpenCvCamera((dir / "missing.avi").string(), camera_file), InputError);
  std::filesystem::create_directories(dir / "empty");
  EXPECT_THROW(OpenCvCamera((dir / "empty").string(), camera_file), InputError);
  EXPECT_THROW(OpenCvCamera((dir / "empty").string(), (dir / "nope.yaml").string()), InputError);
  EXPECT_EQ(OpenCvCamera::Classify("0"), OpenCvCamera::SourceKind::kDevice);
  EXPECT_EQ(OpenCvCamera::Classify("rtsp://10.0.0.3/stream"), OpenCvCamera::SourceKind::kStream);
  EXPECT_EQ(OpenCvCamera::Classify(dir.string()), OpenCvCamera::SourceKind::kImageFolder);
  EXPECT_EQ(OpenCvCamera::Classify("clip.mp4"), OpenCvCamera::SourceKind::kVideoFile);
}

TEST(HwCamera, VideoFileFrameByFrameThenEnd) {
  const auto dir = testing::TempDir("hw_camera_video");
  const std::string video = (dir / "clip.avi").string();
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                           cv::Size(64, 48));
    if (!writer.isOpened()) {
      GTEST_SKIP() << "OpenCV here cannot write MJPG/AVI (no video codec backend)";
    }
    for (int i = 0; i < 5; ++i) writer.write(Solid(64, 48, {0, 40.0 * i, 200}));
  }
  OpenCvCamera cam(video, WriteCameraFile(dir));
  EXPECT_EQ(cam.kind(), OpenCvCamera::SourceKind::kVideoFile);
  for (int i = 0; i < 5; ++i) {
    const Frame f = cam.Capture();
    const cv::Vec3b px = f.bgr.at<cv::Vec3b>(24, 32);
    EXPECT_NEAR(px[1], 40.0 * i, 12) << "frame " << i;  // MJPG is lossy
    EXPECT_NEAR(px[2], 200, 12) << "frame " << i;
  }
  try {
    cam.Capture();
    FAIL() << "expected the end of the video";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("end of the video"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace brickkit
