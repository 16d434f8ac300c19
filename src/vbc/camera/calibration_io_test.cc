#include "vbc/camera/calibration_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

// Three distorted cameras on a ring around the origin, with names that need YAML quoting ("01").
std::vector<Camera> MakeRig() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  const std::vector<std::string> names = {"01", "cam_b", "c-3"};
  std::vector<Camera> rig;
  for (int i = 0; i < 3; ++i) {
    const double angle = 2.0 * M_PI * i / 3 + 0.3;
    Camera camera = LookAtCamera(names[i], Vec3d(4 * std::sin(angle), 1.3, 4 * std::cos(angle)),
                                 Vec3d(jitter(rng), 1.0, jitter(rng)), Vec3d::UnitY(), 45 + i,
                                 1280 + 2 * i, 720 + i);
    camera.fx += 10 * jitter(rng);
    camera.fy += 10 * jitter(rng);
    camera.cx += 100 * jitter(rng);
    camera.cy += 100 * jitter(rng);
    camera.dist = {-0.2 + jitter(rng), 0.05 + jitter(rng), 0.01 * jitter(rng), 0.01 * jitter(rng),
                   i == 1 ? 0.0 : 0.1 * jitter(rng)};
    rig.push_back(camera);
  }
  // Rotations at and near 180 degrees, where Rodrigues conversions are delicate: a camera on +Z
  // looking at the origin has cam_from_world = diag(1, -1, -1).
  rig.push_back(LookAtCamera("pi", Vec3d(0, 1, 5), Vec3d(0, 1, 0), Vec3d::UnitY(), 40, 64, 48));
  rig.push_back(LookAtCamera("near_pi", Vec3d(1e-4, 1 + 1e-5, 5), Vec3d(0, 1, 0), Vec3d::UnitY(),
                             40, 64, 48));
  return rig;
}

// Copies extri.yml to `out_name` in the same folder, letting `edit` change each camera's R_ and
// Rot_; an empty matrix leaves the key out.
void RewriteExtri(
    const fs::path& dir, const std::string& out_name, const std::vector<Camera>& rig,
    const std::function<void(const std::string& name, cv::Mat* r, cv::Mat* rot)>& edit) {
  cv::FileStorage in((dir / "extri.yml").string(), cv::FileStorage::READ);
  cv::FileStorage out((dir / out_name).string(), cv::FileStorage::WRITE);
  out << "names"
      << "[";
  for (const Camera& camera : rig) out << camera.name;
  out << "]";
  for (const Camera& camera : rig) {
    const std::string& name = camera.name;
    cv::Mat r, rot, t;
    in["R_" + name] >> r;
    in["Rot_" + name] >> rot;
    in["T_" + name] >> t;
    edit(name, &r, &rot);
    if (!r.empty()) out << "R_" + name << r;
    if (!rot.empty()) out << "Rot_" + name << rot;
    out << "T_" + name << t;
  }
  out.release();
}

void ExpectSameCameras(const std::vector<Camera>& a, const std::vector<Camera>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("camera " + a[i].name);
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].width, b[i].width);
    EXPECT_EQ(a[i].height, b[i].height);
    EXPECT_NEAR(a[i].fx, b[i].fx, 1e-9);
    EXPECT_NEAR(a[i].fy, b[i].fy, 1e-9);
    EXPECT_NEAR(a[i].cx, b[i].cx, 1e-9);
    EXPECT_NEAR(a[i].cy, b[i].cy, 1e-9);
    for (int j = 0; j < 5; ++j) EXPECT_NEAR(a[i].dist[j], b[i].dist[j], 1e-9) << "dist " << j;
    EXPECT_LT((a[i].cam_from_world.matrix() - b[i].cam_from_world.matrix()).cwiseAbs().maxCoeff(),
              1e-9);
  }
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// Expects `read` to throw InputError whose message contains every string in `parts`.
template <typename F>
void ExpectInputError(const F& read, const std::vector<std::string>& parts) {
  try {
    read();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message lacks '" << part << "': " << e.what();
  }
}

constexpr char kIntriHeader[] = "%YAML:1.0\n---\nnames:\n  - \"a\"\n";
constexpr char kGoodK[] =
    "K_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
    "  data: [ 500., 0., 319.5, 0., 510., 239.5, 0., 0., 1. ]\n";
constexpr char kExtriRodrigues[] =
    "%YAML:1.0\n---\nnames:\n  - \"a\"\n"
    "R_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.1, -0.4, 0.25 ]\n"
    "T_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.5, -1.0, 4.0 ]\n";

TEST(CalibrationIoTest, YamlRoundTripIsExact) {
  const fs::path dir = testing::TempDir("calib_yaml");
  const std::vector<Camera> rig = MakeRig();
  WriteCamerasEasyMocap(rig, dir / "intri.yml", dir / "extri.yml");
  ExpectSameCameras(rig, ReadCamerasEasyMocap({}, dir / "intri.yml", dir / "extri.yml"));
  // The same through the by-path loader, given the folder or the intrinsics file.
  ExpectSameCameras(rig, ReadCameras(dir));
  ExpectSameCameras(rig, ReadCameras(dir / "intri.yml"));
  // No temporary files are left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  EXPECT_EQ(files, 2);
}

TEST(CalibrationIoTest, JsonRoundTripIsExact) {
  const fs::path path = testing::TempDir("calib_json") / "cameras.json";
  const std::vector<Camera> rig = MakeRig();
  WriteCamerasJson(path, rig);
  ExpectSameCameras(rig, ReadCamerasJson(path));
  ExpectSameCameras(rig, ReadCameras(path));
}

TEST(CalibrationIoTest, ReadsEasyMocapRodriguesWithoutSize) {
  const fs::path dir = testing::TempDir("calib_rodrigues");
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK +
                                   "dist_a: !!opencv-matrix\n  rows: 5\n  cols: 1\n  dt: d\n"
                                   "  data: [ -0.1, 0.02, 0.001, -0.002, 0.003 ]\n");
  WriteText(dir / "extri.yml", kExtriRodrigues);
  const std::vector<Camera> cameras = ReadCameras(dir);
  ASSERT_EQ(cameras.size(), 1u);
  const Camera& c = cameras[0];
  EXPECT_EQ(c.name, "a");
  EXPECT_EQ(c.fx, 500.0);
  EXPECT_EQ(c.fy, 510.0);
  EXPECT_EQ(c.cx, 319.5);
  EXPECT_EQ(c.cy, 239.5);
  // No H_/W_: the size comes from the principal point, 2 c + 1.
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.dist[0], -0.1);
  EXPECT_EQ(c.dist[4], 0.003);
  // The rotation is the Rodrigues vector's.
  cv::Mat r;
  cv::Rodrigues(cv::Vec3d(0.1, -0.4, 0.25), r);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(c.cam_from_world.linear()(i, j), r.at<double>(i, j), 1e-12);
  EXPECT_EQ(c.cam_from_world.translation(), Vec3d(0.5, -1.0, 4.0));

  // An explicit default size wins over the derived one.
  CalibrationReadOptions options;
  options.default_width = 1000;
  options.default_height = 800;
  const Camera sized = ReadCameras(options, dir)[0];
  EXPECT_EQ(sized.width, 1000);
  EXPECT_EQ(sized.height, 800);
}

TEST(CalibrationIoTest, AcceptsFourAndEightDistortionCoefficients) {
  const fs::path dir = testing::TempDir("calib_dist_counts");
  WriteText(dir / "extri.yml", kExtriRodrigues);
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK +
                                   "dist_a: !!opencv-matrix\n  rows: 1\n  cols: 4\n  dt: d\n"
                                   "  data: [ -0.1, 0.02, 0.001, -0.002 ]\n");
  Camera c = ReadCameras(dir)[0];
  EXPECT_EQ(c.dist[3], -0.002);
  EXPECT_EQ(c.dist[4], 0.0);

  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK +
                                   "dist_a: !!opencv-matrix\n  rows: 1\n  cols: 8\n  dt: d\n"
                                   "  data: [ -0.1, 0.02, 0.001, -0.002, 0.004, 0, 0, 0 ]\n");
  c = ReadCameras(dir)[0];
  EXPECT_EQ(c.dist[4], 0.004);

  // A non-zero k4 cannot be represented.
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK +
                                   "dist_a: !!opencv-matrix\n  rows: 1\n  cols: 8\n  dt: d\n"
                                   "  data: [ -0.1, 0.02, 0.001, -0.002, 0.004, 0.5, 0, 0 ]\n");
  ExpectInputError([&] { ReadCameras(dir); }, {"intri.yml", "'a'", "dist_a", "k4"});

  // Six coefficients is not an OpenCV model.
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK +
                                   "dist_a: !!opencv-matrix\n  rows: 1\n  cols: 6\n  dt: d\n"
                                   "  data: [ 0, 0, 0, 0, 0, 0 ]\n");
  ExpectInputError([&] { ReadCameras(dir); }, {"dist_a", "1x6"});
}

TEST(CalibrationIoTest, RotAndRodriguesMustAgree) {
  const fs::path dir = testing::TempDir("calib_rot_agree");
  const std::vector<Camera> rig = MakeRig();
  WriteCamerasEasyMocap(rig, dir / "intri.yml", dir / "extri.yml");
  // Turn cam_b's Rodrigues vector into another rotation; Rot_cam_b stays.
  RewriteExtri(dir, "extri_bad.yml", rig, [](const std::string& name, cv::Mat* r, cv::Mat*) {
    if (name == "cam_b") r->at<double>(0) += 0.01;
  });
  ExpectInputError([&] { ReadCamerasEasyMocap({}, dir / "intri.yml", dir / "extri_bad.yml"); },
                   {"extri_bad.yml", "'cam_b'", "Rot_cam_b", "R_cam_b", "disagree"});
}

TEST(CalibrationIoTest, RodriguesAloneGivesTheSameCameras) {
  const fs::path dir = testing::TempDir("calib_rodrigues_only");
  const std::vector<Camera> rig = MakeRig();
  WriteCamerasEasyMocap(rig, dir / "intri.yml", dir / "extri.yml");
  RewriteExtri(dir, "extri_r.yml", rig,
               [](const std::string&, cv::Mat*, cv::Mat* rot) { *rot = cv::Mat(); });
  ExpectSameCameras(rig, ReadCamerasEasyMocap({}, dir / "intri.yml", dir / "extri_r.yml"));
  // And R_ given as a 3x3 matrix instead of a vector.
  RewriteExtri(dir, "extri_m.yml", rig, [](const std::string&, cv::Mat* r, cv::Mat* rot) {
    *r = rot->clone();
    *rot = cv::Mat();
  });
  ExpectSameCameras(rig, ReadCamerasEasyMocap({}, dir / "intri.yml", dir / "extri_m.yml"));
}

TEST(CalibrationIoTest, MissingKNamesTheCameraAndKey) {
  const fs::path dir = testing::TempDir("calib_missing_k");
  WriteText(dir / "intri.yml", std::string(kIntriHeader));
  WriteText(dir / "extri.yml", kExtriRodrigues);
  ExpectInputError([&] { ReadCameras(dir); }, {"intri.yml", "camera 'a'", "K_a"});
}

TEST(CalibrationIoTest, MissingTNamesTheCamera) {
  const fs::path dir = testing::TempDir("calib_missing_t");
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK);
  WriteText(dir / "extri.yml",
            "%YAML:1.0\n---\nR_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n"
            "  data: [ 0.1, -0.4, 0.25 ]\n");
  ExpectInputError([&] { ReadCameras(dir); }, {"extri.yml", "camera 'a'", "T_a"});
}

TEST(CalibrationIoTest, BadShapeIsReported) {
  const fs::path dir = testing::TempDir("calib_bad_shape");
  WriteText(dir / "intri.yml", std::string(kIntriHeader) +
                                   "K_a: !!opencv-matrix\n  rows: 2\n  cols: 3\n  dt: d\n"
                                   "  data: [ 500., 0., 319.5, 0., 510., 239.5 ]\n");
  WriteText(dir / "extri.yml", kExtriRodrigues);
  ExpectInputError([&] { ReadCameras(dir); }, {"camera 'a'", "K_a", "2x3", "3x3"});

  // A translation with two entries.
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK);
  WriteText(dir / "extri.yml",
            "%YAML:1.0\n---\nR_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n"
            "  data: [ 0.1, -0.4, 0.25 ]\n"
            "T_a: !!opencv-matrix\n  rows: 2\n  cols: 1\n  dt: d\n  data: [ 0.5, -1.0 ]\n");
  ExpectInputError([&] { ReadCameras(dir); }, {"extri.yml", "T_a", "2x1"});
}

TEST(CalibrationIoTest, NanAndNonRotationAreReported) {
  const fs::path dir = testing::TempDir("calib_nan");
  WriteText(dir / "intri.yml", std::string(kIntriHeader) +
                                   "K_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                                   "  data: [ .Nan, 0., 319.5, 0., 510., 239.5, 0., 0., 1. ]\n");
  WriteText(dir / "extri.yml", kExtriRodrigues);
  ExpectInputError([&] { ReadCameras(dir); }, {"camera 'a'", "K_a", "NaN"});

  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK);
  WriteText(dir / "extri.yml",
            "%YAML:1.0\n---\nRot_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
            "  data: [ 1., 0., 0., 0., 1., 0., 0., 0., -1. ]\n"
            "T_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.5, -1.0, 4.0 ]\n");
  ExpectInputError([&] { ReadCameras(dir); }, {"camera 'a'", "rotation"});
}

TEST(CalibrationIoTest, MissingFileNamesAndNotYamlAreReported) {
  const fs::path dir = testing::TempDir("calib_files");
  fs::remove_all(dir / "nowhere");
  ExpectInputError([&] { ReadCameras(dir / "nowhere"); }, {"nowhere", "no such"});
  ExpectInputError([&] { ReadCameras(dir / "nowhere.json"); }, {"nowhere.json", "no such"});

  // A folder with only intri.yml.
  const fs::path half = dir / "half";
  fs::create_directories(half);
  WriteText(half / "intri.yml", std::string(kIntriHeader) + kGoodK);
  fs::remove(half / "extri.yml");
  ExpectInputError([&] { ReadCameras(half); }, {"half", "extri.yml"});

  // Not YAML at all.
  const fs::path bad = dir / "bad";
  fs::create_directories(bad);
  WriteText(bad / "intri.yml", "this is: [not, closed\n::\n");
  WriteText(bad / "extri.yml", kExtriRodrigues);
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "line 2", "',' or ']' expected"});

  // The files on which OpenCV 4.6's YAML parser never returned (fuzz findings): vbc's reader
  // refuses them, naming the line.
  WriteText(bad / "intri.yml", "%YAML:1.0\n e:a\nnms  - cam00\n   ro");
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "line 2", "e:a"});
  WriteText(bad / "intri.yml", "%YAML:1.\n   - 3\n...-\n");  // another one
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "line 1", "%YAML:1."});
  WriteText(bad / "intri.yml", "%YAML:1.0\n   - 3\n...-\n");
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "line 2", "- 3"});
  WriteText(bad / "intri.yml", "%YAML:1.0\nnames:\n   - 3\n...-\n");
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "line 4", "...-"});
  WriteText(bad / "intri.yml", std::string("%YAML:1.0\n---\0\x1bnames:\n   - cam01\n", 33));  // a third
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "line 2", "control character"});

  // YAML without a names list, and with an empty one.
  WriteText(bad / "intri.yml", std::string("%YAML:1.0\n---\n") + kGoodK);
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "names"});
  WriteText(bad / "intri.yml", std::string("%YAML:1.0\n---\nnames: []\n") + kGoodK);
  ExpectInputError([&] { ReadCameras(bad); }, {"intri.yml", "names", "empty"});

  // Unknown kind of path.
  WriteText(dir / "cameras.txt", "x");
  ExpectInputError([&] { ReadCameras(dir / "cameras.txt"); }, {"cameras.txt", ".json"});
}

TEST(CalibrationIoTest, JsonErrorsNameTheCameraAndField) {
  const fs::path path = testing::TempDir("calib_json_errors") / "cameras.json";
  Json json = Json{{"cameras", Json::array({CameraToJson(MakeRig()[1])})}};
  json["cameras"][0]["R"] = {1, 0, 0, 0, 1, 0};
  WriteJsonFile(path, json);
  ExpectInputError([&] { ReadCamerasJson(path); }, {"cameras.json", "'cam_b'", "'R'", "9"});

  json["cameras"][0].erase("R");
  WriteJsonFile(path, json);
  ExpectInputError([&] { ReadCamerasJson(path); }, {"'cam_b'", "missing field 'R'"});

  json = Json{{"cameras", Json::array({CameraToJson(MakeRig()[0]), CameraToJson(MakeRig()[0])})}};
  WriteJsonFile(path, json);
  ExpectInputError([&] { ReadCamerasJson(path); }, {"'01'", "twice"});
}

TEST(CalibrationIoTest, WriteRejectsNamesThatAreNotYamlKeys) {
  std::vector<Camera> rig = MakeRig();
  rig[2].name = "cam 3";
  const fs::path dir = testing::TempDir("calib_bad_name");
  ExpectInputError([&] { WriteCamerasEasyMocap(rig, dir / "intri.yml", dir / "extri.yml"); },
                   {"'cam 3'", "YAML key"});
}

}  // namespace
}  // namespace vbc

namespace vbc {
namespace {

TEST(CalibrationIoTest, InconsistentCameraNamesAreAnError) {
  const fs::path dir = testing::TempDir("calib_names");
  WriteText(dir / "intri.yml", std::string(kIntriHeader) + kGoodK);
  // extri.yml lists a camera the intrinsics do not know.
  std::string extri = kExtriRodrigues;
  const std::string names = "names:\n  - \"a\"\n";
  extri.replace(extri.find(names), names.size(), "names:\n  - \"a\"\n  - \"b\"\n");
  WriteText(dir / "extri.yml", extri);
  ExpectInputError([&] { ReadCameras(dir); }, {"extri.yml", "'names'", "differ"});
}

}  // namespace
}  // namespace vbc
