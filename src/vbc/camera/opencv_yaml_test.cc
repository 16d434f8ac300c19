#include "vbc/camera/opencv_yaml.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>

#include "vbc/camera/calibration_io.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

const YamlValue& Get(const YamlDocument& document, const std::string& key) {
  const YamlValue* value = document.Find(key);
  if (value == nullptr) throw LogicError("the document lacks '" + key + "'");
  return *value;
}

// Expects the value to be a matrix equal, entry for entry, to `expected` (converted to double).
void ExpectMatrix(const YamlValue& value, const cv::Mat& expected, char depth) {
  ASSERT_EQ(value.kind, YamlValue::Kind::kMatrix);
  EXPECT_EQ(value.matrix.rows, expected.rows);
  EXPECT_EQ(value.matrix.cols, expected.cols);
  EXPECT_EQ(value.matrix.depth, depth);
  cv::Mat as_double;
  expected.convertTo(as_double, CV_64F);
  ASSERT_EQ(value.matrix.data.size(), as_double.total());
  for (int i = 0; i < static_cast<int>(as_double.total()); ++i)
    EXPECT_EQ(value.matrix.data[i], as_double.at<double>(i)) << "entry " << i;
}

TEST(OpenCvYamlTest, ReadsWhatFileStorageWrites) {
  const fs::path path = testing::TempDir("opencv_yaml_written") / "written.yml";
  const std::vector<std::string> names = {
      "01", "cam b", "q\"uote", "back\\slash", "tab\there", "colon: x", "#hash", "-dash", "a'b"};
  cv::Mat m(10, 10, CV_64F);
  cv::RNG rng(7);
  rng.fill(m, cv::RNG::UNIFORM, -1e5, 1e5);
  const cv::Mat bytes(2, 3, CV_8U, cv::Scalar(7));
  const cv::Mat floats(2, 2, CV_32F, cv::Scalar(0.1f));
  const cv::Mat ints(1, 3, CV_32S, cv::Scalar(-3));
  {
    cv::FileStorage storage(path.string(), cv::FileStorage::WRITE);
    storage << "names"
            << "[";
    for (const std::string& name : names) storage << name;
    storage << "]";
    storage << "flow"
            << "[:" << 1 << 2.5 << "s"
            << "]";
    storage << "i" << 42 << "r" << 1e300 << "nan" << std::nan("") << "inf" << HUGE_VAL << "ninf"
            << -HUGE_VAL << "tiny" << 4.9406564584124654e-324 << "s"
            << "hello world";
    storage << "M" << m << "M8" << bytes << "Mf" << floats << "Mi" << ints << "empty" << cv::Mat();
  }
  const YamlDocument document = ReadOpenCvYaml(path);
  EXPECT_EQ(document.source, path.string());

  const YamlValue& listed = Get(document, "names");
  ASSERT_EQ(listed.kind, YamlValue::Kind::kList);
  ASSERT_EQ(listed.list.size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(listed.list[i].kind, YamlScalar::Kind::kString);
    EXPECT_EQ(listed.list[i].text, names[i]);
  }
  const YamlValue& flow = Get(document, "flow");
  ASSERT_EQ(flow.list.size(), 3u);
  EXPECT_EQ(flow.list[0].kind, YamlScalar::Kind::kInteger);
  EXPECT_EQ(flow.list[1].kind, YamlScalar::Kind::kReal);
  EXPECT_EQ(flow.list[1].number, 2.5);
  EXPECT_EQ(flow.list[2].text, "s");

  EXPECT_EQ(Get(document, "i").scalar.integer, 42);
  EXPECT_EQ(Get(document, "r").scalar.number, 1e300);
  EXPECT_TRUE(std::isnan(Get(document, "nan").scalar.number));
  EXPECT_EQ(Get(document, "inf").scalar.number, HUGE_VAL);
  EXPECT_EQ(Get(document, "ninf").scalar.number, -HUGE_VAL);
  EXPECT_EQ(Get(document, "tiny").scalar.number, 4.9406564584124654e-324);
  EXPECT_EQ(Get(document, "s").scalar.text, "hello world");

  ExpectMatrix(Get(document, "M"), m, 'd');
  ExpectMatrix(Get(document, "M8"), bytes, 'u');
  ExpectMatrix(Get(document, "Mf"), floats, 'f');
  ExpectMatrix(Get(document, "Mi"), ints, 'i');
  EXPECT_EQ(Get(document, "empty").matrix.rows, 0);
  EXPECT_TRUE(Get(document, "empty").matrix.data.empty());
  EXPECT_EQ(document.keys.front(), "names");
  EXPECT_EQ(document.keys.back(), "empty");
}

// What vbc writes (through cv::FileStorage) is read by vbc's reader as OpenCV reads it.
TEST(OpenCvYamlTest, AgreesWithFileStorageOnTheCalibrationsVbcWrites) {
  const fs::path dir = testing::TempDir("opencv_yaml_vbc");
  std::vector<Camera> rig;
  for (int i = 0; i < 3; ++i) {
    Camera camera =
        LookAtCamera("c" + std::to_string(i), Vec3d(3 * std::sin(i), 1.2, 3 * std::cos(i)),
                     Vec3d(0, 1, 0), Vec3d::UnitY(), 40 + 3 * i, 640 + 2 * i, 480);
    camera.dist = {-0.2 + 0.01 * i, 0.05, 1e-3, -2e-3, 1e-17};
    rig.push_back(camera);
  }
  WriteCamerasEasyMocap(rig, dir / "intri.yml", dir / "extri.yml");
  for (const char* file : {"intri.yml", "extri.yml"}) {
    SCOPED_TRACE(file);
    const YamlDocument document = ReadOpenCvYaml(dir / file);
    cv::FileStorage storage((dir / file).string(), cv::FileStorage::READ);
    for (const std::string& key : document.keys) {
      SCOPED_TRACE(key);
      const YamlValue& value = Get(document, key);
      const cv::FileNode node = storage[key];
      if (value.kind == YamlValue::Kind::kMatrix) {
        cv::Mat m;
        node >> m;
        ExpectMatrix(value, m, 'd');
      } else if (value.kind == YamlValue::Kind::kList) {
        ASSERT_EQ(value.list.size(), node.size());
        for (size_t i = 0; i < value.list.size(); ++i)
          EXPECT_EQ(value.list[i].text, static_cast<std::string>(node[static_cast<int>(i)]));
      } else {
        EXPECT_EQ(value.scalar.integer, static_cast<int>(node));
      }
    }
    EXPECT_EQ(document.keys.size(),
              1 + 4 * rig.size() - (file == std::string("extri.yml") ? rig.size() : 0));
  }
}

TEST(OpenCvYamlTest, ReadsTheFormsOfTheSubset) {
  const std::string text =
      "\xEF\xBB\xBF%YAML 1.2  # a byte order mark, another version\r\n"
      "--- # the start\r\n"
      "# a comment line\n"
      "\n"
      "flow : [ 1, # a comment inside the list\n"
      "  .5, 5., 1E3, +2, -.inf,\n"
      "\n"
      "  1e-400, 1.5.3, 12abc, 99999999999999999999, 'it''s', \"a,b\" ]  # end\n"
      "block:\n"
      "- first   # at column 1\n"
      "- 'second'\n"
      "M: !!opencv-matrix  # fields in another order\n"
      "    data: [ 1, 2,\n"
      "3, 4 ]\n"
      "    dt: \"d\"\n"
      "    cols: 2\n"
      "    rows: 2\n"
      "plain: a#b c  # only ' #' starts a comment\n"
      "...\n"
      "# comments after the end\n";
  const YamlDocument document = ParseOpenCvYaml(text, "forms.yml");
  ASSERT_EQ(document.keys, (std::vector<std::string>{"flow", "block", "M", "plain"}));
  const std::vector<YamlScalar>& flow = Get(document, "flow").list;
  ASSERT_EQ(flow.size(), 12u);
  EXPECT_EQ(flow[0].line, 5);
  EXPECT_EQ(flow[1].number, 0.5);
  EXPECT_EQ(flow[2].number, 5.0);
  EXPECT_EQ(flow[3].number, 1000.0);
  EXPECT_EQ(flow[3].kind, YamlScalar::Kind::kReal);
  EXPECT_EQ(flow[4].integer, 2);
  EXPECT_EQ(flow[5].number, -HUGE_VAL);
  EXPECT_EQ(flow[6].number, 0.0);  // below a double's range: zero
  EXPECT_EQ(flow[6].line, 8);
  EXPECT_EQ(flow[7].kind, YamlScalar::Kind::kString);
  EXPECT_EQ(flow[8].text, "12abc");
  EXPECT_EQ(flow[9].kind, YamlScalar::Kind::kReal);  // beyond int64
  EXPECT_EQ(flow[10].text, "it's");
  EXPECT_EQ(flow[11].text, "a,b");
  const std::vector<YamlScalar>& block = Get(document, "block").list;
  ASSERT_EQ(block.size(), 2u);
  EXPECT_EQ(block[0].text, "first");
  EXPECT_EQ(block[1].text, "second");
  const YamlMatrix& m = Get(document, "M").matrix;
  EXPECT_EQ(m.rows, 2);
  EXPECT_EQ(m.data, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(Get(document, "plain").scalar.text, "a#b c");
  EXPECT_EQ(Get(document, "plain").line, 18);
  EXPECT_EQ(document.Find("absent"), nullptr);
  EXPECT_TRUE(ParseOpenCvYaml("", "empty.yml").keys.empty());
}

struct Malformed {
  std::string what;
  std::string text;
  int line;
  std::string problem;  // a part of the message
};

TEST(OpenCvYamlTest, MalformedInputsNameTheFileTheLineAndTheProblem) {
  const std::string matrix = "M: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n";
  const std::vector<Malformed> cases = {
      {"truncated matrix data", matrix + "   data: [ 1., 2.,\n", 5, "not closed"},
      {"truncated matrix fields", "M: !!opencv-matrix\n   rows: 3\n", 1, "lacks 'cols'"},
      {"rows x cols mismatch", matrix + "   data: [ 1, 2, 3, 4, 5, 6, 7, 8 ]\n", 5,
       "rows x cols = 9"},
      {"unknown tag", "M: !!opencv-nd-matrix\n   sizes: [ 1 ]\n", 1,
       "unknown tag '!!opencv-nd-matrix'"},
      {"tab indentation", "M: !!opencv-matrix\n\trows: 3\n", 2, "tab in the indentation"},
      {"unterminated flow list", "names: [ a, b\n", 1, "not closed"},
      {"flow list running into the next key", "names: [ a, b\nK_a: 1\n", 2,
       "(opened on line 1): ',' or ']' expected"},
      {"NUL byte", std::string("names:\n  - a\0b\n", 15), 2, "control character (0x00)"},
      {"escape byte", "a: \x1b\n", 1, "control character (0x1b)"},
      {"huge rows", "M: !!opencv-matrix\n   rows: 100000000\n", 2, "an integer in [0, 1000000]"},
      {"huge rows x cols",
       "M: !!opencv-matrix\n   rows: 1000000\n   cols: 1000000\n   dt: d\n   data: []\n", 1,
       "more than the 1000000"},
      {"negative cols", "M: !!opencv-matrix\n   rows: 1\n   cols: -1\n", 3, "an integer in [0"},
      {"unknown matrix field", matrix + "   step: 8\n", 5, "unknown field 'step'"},
      {"matrix data of strings",
       "M: !!opencv-matrix\n   rows: 1\n   cols: 2\n   dt: d\n   data: [ 1, x ]\n", 5,
       "'x' in the data"},
      {"real data in an integer matrix",
       "M: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: i\n   data: [ 1.5 ]\n", 5,
       "an integer (dt: i)"},
      {"multi-channel matrix", "M: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: 3d\n", 4,
       "one channel"},
      {"block data", matrix + "   data:\n      - 1\n", 5,
       "'data:' in the matrix 'M' (line 1) has no value"},
      {"scalar data", matrix + "   data: 1\n", 5, "a list '[ ... ]' of numbers expected"},
      {"rows without a value", "M: !!opencv-matrix\n   rows:\n", 2,
       "'rows:' in the matrix 'M' (line 1) has no value"},
      {"duplicate key", "a: 1\na: 2\n", 2, "appears twice (first on line 1)"},
      {"second document", "a: 1\n---\nb: 2\n", 2, "second document"},
      {"content after the end", "a: 1\n...\nb: 2\n", 3, "after the document's end"},
      {"late directive", "a: 1\n%YAML:1.0\n", 2, "directives come first"},
      {"unknown directive", "%TAG ! tag:x\n", 1, "not a directive vbc reads"},
      {"nested list", "a: [ [ 1 ], 2 ]\n", 1, "a list inside a list"},
      {"flow mapping", "a: { b: 1 }\n", 1, "flow mapping"},
      {"block mapping", "map:\n   a: 1\n", 1, "has no value"},
      {"key without value at the end", "a: 1\nnames:\n", 2, "no '- item' lines follow"},
      {"misaligned item", "names:\n   - a\n  - b\n", 3, "at column 3"},
      {"empty item", "names:\n   -\n", 2, "empty item"},
      {"two commas", "a: [ 1,, 2 ]\n", 1, "',' without a value"},
      {"trailing comma", "a: [ 1, 2, ]\n", 1, "right after ','"},
      {"missing comma", "a: [ \"x\" \"y\" ]\n", 1, "',' or ']' expected"},
      {"text after a list", "a: [ 1 ] 2\n", 1, "'2' after the list 'a'"},
      {"unclosed quote", "a: \"abc\n", 1, "not closed on its line"},
      {"unknown escape", "a: \"\\q\"\n", 1, "unknown escape '\\q'"},
      {"indented key", " a: 1\n", 1, "indented by 1"},
      {"not a key", "just words\n", 1, "not a top-level entry"},
      {"mapping in a value", "a: b: c\n", 1, "': ' inside a value"},
      {"number beyond a double", "a: 1e400\n", 1, "beyond a double's range"},
      {"anchor", "a: &x 1\n", 1, "anchor"},
      {"block scalar", "a: |\n  text\n", 1, "block scalar"},
      {"item on the key's line", "names: - a\n", 1, "'- ' list item here"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string message =
        testing::InputErrorMessage([&] { ParseOpenCvYaml(c.text, "bad.yml"); });
    EXPECT_NE(message.find(fmt::format("bad.yml: line {}: ", c.line)), std::string::npos)
        << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << message;
  }
}

TEST(OpenCvYamlTest, MatricesUpToTheLimitAreRead) {
  const auto matrix_text = [](int rows, int cols, int64_t values) {
    std::string text = fmt::format(
        "M: !!opencv-matrix\n   rows: {}\n   cols: {}\n   dt: d\n   data: [ 0", rows, cols);
    text.reserve(text.size() + 3 * values);
    for (int64_t i = 1; i < values; ++i) text += i % 16 ? ", 0" : ",\n 0";
    return text + " ]\n";
  };
  const YamlDocument document = ParseOpenCvYaml(matrix_text(1000, 1000, 1'000'000), "big.yml");
  EXPECT_EQ(Get(document, "M").matrix.data.size(), 1'000'000u);
  const std::string message = testing::InputErrorMessage(
      [&] { ParseOpenCvYaml(matrix_text(1000, 1001, 1'001'000), "big.yml"); });
  EXPECT_NE(message.find("more than 1000000 values"), std::string::npos) << message;
}

// The inputs on which OpenCV 4.6's YAML parser never returned (fuzz/regressions/) are read or
// refused at once, split into intri.yml and extri.yml as the harness splits them.
TEST(OpenCvYamlTest, FuzzRegressionInputsAreHandledAtOnce) {
  const fs::path folder = fs::path(VBC_FUZZ_REGRESSIONS_DIR) / "cameras_easymocap";
  ASSERT_TRUE(fs::is_directory(folder)) << folder;
  int files = 0;
  for (const fs::directory_entry& file : fs::directory_iterator(folder)) {
    if (!file.is_regular_file() || file.path().filename() == "README.md") continue;
    SCOPED_TRACE(file.path().string());
    std::ifstream in(file.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty()) continue;
    const size_t split =
        1 + static_cast<size_t>(static_cast<unsigned char>(bytes[0])) * (bytes.size() - 1) / 255;
    const auto start = std::chrono::steady_clock::now();
    for (const std::string_view half :
         {std::string_view(bytes).substr(1, split - 1), std::string_view(bytes).substr(split)}) {
      try {
        ParseOpenCvYaml(half, "regression.yml");
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("regression.yml: line "), std::string::npos)
            << e.what();
      }
    }
    // A hang guard, not a measurement: these took OpenCV forever.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
    ++files;
  }
  EXPECT_GE(files, 4);
}

// EasyMocap calibrations in the shared data, when there are any, read as OpenCV reads them.
TEST(OpenCvYamlTest, ReadsEasyMocapCalibrationsOfTheSharedData) {
  const fs::path root = testing::SharedDataDir() / "multiview";
  std::vector<fs::path> intri_files;
  if (fs::is_directory(root))
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root))
      if (entry.is_regular_file() && entry.path().filename() == "intri.yml")
        intri_files.push_back(entry.path());
  if (intri_files.empty()) GTEST_SKIP() << "no EasyMocap intri.yml under " << root;
  for (const fs::path& intri : intri_files) {
    SCOPED_TRACE(intri.string());
    const YamlDocument document = ReadOpenCvYaml(intri);
    cv::FileStorage storage(intri.string(), cv::FileStorage::READ);
    for (const std::string& key : document.keys) {
      const YamlValue& value = Get(document, key);
      if (value.kind != YamlValue::Kind::kMatrix) continue;
      cv::Mat m;
      storage[key] >> m;
      SCOPED_TRACE(key);
      ExpectMatrix(value, m, value.matrix.depth);
    }
    if (fs::exists(intri.parent_path() / "extri.yml"))
      EXPECT_FALSE(ReadCameras(intri.parent_path()).empty());
  }
}

}  // namespace
}  // namespace vbc
