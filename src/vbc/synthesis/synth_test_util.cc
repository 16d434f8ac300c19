#include "vbc/synthesis/synth_test_util.h"

namespace vbc::synth_test {

std::vector<Camera> SmallRig() {
  std::vector<Camera> cameras;
  for (int c = 0; c < 5; ++c) {
    const double a = 2 * M_PI * c / 5;
    const double y = c % 2 == 0 ? 1.2 : 1.8;
    cameras.push_back(LookAtCamera(fmt::format("cam{:02d}", c), Vec3d(3.2 * std::sin(a), y, 3.2 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, kWidth, kHeight));
  }
  return cameras;
}

RasterBuffers RenderPose(const Actor& actor, const Pose& pose, const Camera& camera, int supersample) {
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  RasterOptions ro;
  ro.supersample = supersample;
  ro.compute_labels = true;
  ro.compute_coverage = true;
  RasterBuffers b;
  Rasterize(ro, camera, positions, actor.mesh.faces, actor.face_parts, &b);
  return b;
}

cv::Mat LabelImage(const RasterBuffers& b) {
  return cv::Mat(b.height, b.width, CV_8UC1, const_cast<uint8_t*>(b.labels.data())).clone();
}

bool IsTorso(uint8_t l) {
  return l == static_cast<uint8_t>(BodyPart::kChest) || l == static_cast<uint8_t>(BodyPart::kAbdomen);
}

cv::Mat ReadRgba(const fs::path& file) {
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(m.empty()) << file;
  EXPECT_EQ(m.type(), CV_8UC4) << file;
  return m;
}

std::string FrameName(int t) { return fmt::format("frame_{:06d}.png", t); }

int CountGreen(const cv::Mat& bgr, const cv::Mat& where) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      if (!where.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += p[1] > 120 && p[1] > p[0] + 60 && p[1] > p[2] + 60;
    }
  }
  return n;
}

void CopyFolder(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

fs::path* SynthTest::dir_ = nullptr;
Actor* SynthTest::actor_ = nullptr;
Json* SynthTest::full_summary_ = nullptr;

}  // namespace vbc::synth_test
