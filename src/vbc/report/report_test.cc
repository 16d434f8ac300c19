#include "vbc/report/report.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/report/html.h"
#include "vbc/report/report_images.h"
#include "vbc/report/report_test_util.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/file_read.h"
#include "vbc/util/strings.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using testing::InputErrorMessage;
using testing::TempDir;

ReportInputs InputsOf(const testing::ReportFixture& fx) {
  return {.eval_dir = fx.eval, .truth = fx.truth, .results = fx.results, .plan = fx.plan};
}

// The src of every <img>, in page order (std::regex overflows the stack on data: URIs).
std::vector<std::string> ImageSources(const std::string& html) {
  std::vector<std::string> sources;
  const std::string open = "<img src=\"";
  for (size_t at = html.find(open); at != std::string::npos; at = html.find(open, at)) {
    at += open.size();
    const size_t end = html.find('"', at);
    sources.push_back(html.substr(at, end - at));
  }
  return sources;
}

cv::Mat DecodeDataUri(const std::string& uri) {
  const size_t comma = uri.find(',');
  if (uri.rfind("data:image/", 0) != 0 || comma == std::string::npos ||
      uri.substr(comma - 7, 7) != ";base64")
    return {};
  const std::string bytes = Base64Decode(uri.substr(comma + 1));
  return cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
}

TEST(Html, EscapesSpecials) {
  EXPECT_EQ(HtmlEscape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(HtmlEscape("plain"), "plain");
}

TEST(Html, Base64RoundTripsAndMatchesKnownValues) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  std::string bytes;
  for (int i = 0; i < 1000; ++i) bytes += static_cast<char>((i * 37) & 0xff);
  EXPECT_EQ(Base64Decode(Base64Encode(bytes)), bytes);
  EXPECT_THROW(Base64Decode("ab$c"), InputError);
}

TEST(Html, FlattensNestedJson) {
  const Json j = {{"mls", {{"alpha", 2.5}, {"kind", "rigid"}}}, {"n", 3}, {"v", {1, 2}}};
  const auto flat = FlattenJson(j);
  ASSERT_EQ(flat.size(), 4u);
  EXPECT_EQ(flat[0], (std::pair<std::string, std::string>("mls.alpha", "2.5")));
  EXPECT_EQ(flat[1], (std::pair<std::string, std::string>("mls.kind", "rigid")));
  EXPECT_EQ(flat[2], (std::pair<std::string, std::string>("n", "3")));
  EXPECT_EQ(flat[3], (std::pair<std::string, std::string>("v", "[1,2]")));
}

TEST(ReportImages, CropIsPaddedUnionOfMasks) {
  const cv::Size size(100, 80);
  cv::Mat a(size, CV_8UC1, cv::Scalar(0)), b = a.clone();
  a(cv::Rect(20, 20, 10, 10)).setTo(255);
  b(cv::Rect(40, 30, 10, 20)).setTo(255);
  // Union (20, 20)-(50, 50), longer side 30, padding 0.1 -> 4 px (the minimum).
  EXPECT_EQ(ActorCrop({a, b}, size, 0.1), cv::Rect(16, 16, 38, 38));
  EXPECT_EQ(ActorCrop({a, b}, size, 1.0), cv::Rect(0, 0, 80, 80));  // clipped
  EXPECT_EQ(ActorCrop({cv::Mat(size, CV_8UC1, cv::Scalar(0))}, size, 0.1), cv::Rect(0, 0, 100, 80));
}

TEST(ReportImages, HeatMapIsBlackWhereEqualAndGreyOutsideRegion) {
  const cv::Size size(40, 30);
  cv::Mat truth(size, CV_8UC3, cv::Scalar(100, 100, 100)), result = truth.clone();
  result(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(100, 100, 200));  // error 100 >= max
  cv::Mat region(size, CV_8UC1, cv::Scalar(255));
  region(cv::Rect(30, 20, 10, 10)).setTo(0);
  const cv::Mat heat = ErrorHeatMap(result, truth, region, 64);
  const cv::Vec3b zero = heat.at<cv::Vec3b>(15, 15);
  EXPECT_LT(zero[0] + zero[1] + zero[2], 10);  // inferno(0) is (nearly) black
  EXPECT_EQ(heat.at<cv::Vec3b>(25, 35), cv::Vec3b::all(kOutsideRegionGrey));
  const cv::Vec3b top = heat.at<cv::Vec3b>(5, 5);
  EXPECT_GT(top[0] + top[1] + top[2], 500);  // inferno(255) is pale yellow
}

TEST(Report, ChoosesEvenlySpacedFramesAndTheWorst) {
  EXPECT_EQ(ChooseReportFrames(90, 4, 17), (std::vector<int>{0, 17, 30, 59, 89}));
  EXPECT_EQ(ChooseReportFrames(90, 4, 30), (std::vector<int>{0, 30, 59, 89}));
  EXPECT_EQ(ChooseReportFrames(3, 4, -1), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(ChooseReportFrames(1, 4, 0), (std::vector<int>{0}));
  EXPECT_EQ(ParseFrameList("0, 30,60", "--frames"), (std::vector<int>{0, 30, 60}));
  EXPECT_NE(InputErrorMessage([] { ParseFrameList("0,x", "--frames"); }).find("--frames"),
            std::string::npos);
}

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(TempDir("report"));
    fixture_ = new testing::ReportFixture(testing::MakeReportFixture(*dir_ / "in"));
  }
  static void TearDownTestSuite() {
    delete fixture_;
    delete dir_;
  }
  static fs::path* dir_;
  static testing::ReportFixture* fixture_;
};
fs::path* ReportTest::dir_ = nullptr;
testing::ReportFixture* ReportTest::fixture_ = nullptr;

TEST_F(ReportTest, WritesEverySectionWithDecodableEmbeddedImages) {
  ReportOptions options;
  options.title = "Run <1> & \"two\"";
  const fs::path out = *dir_ / "out" / "report.html";
  fs::remove_all(out.parent_path());
  const ReportSummary summary = WriteReport(options, InputsOf(*fixture_), out);
  ASSERT_TRUE(fs::exists(out));
  const std::string html = ReadFileToString(out);
  EXPECT_EQ(summary.bytes, static_cast<int64_t>(html.size()));

  for (const char* id : {"run", "metrics", "plots", "retrieval", "frames", "timings", "options"})
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\""), std::string::npos) << id;
  for (const char* text : {"Share of frames", "Timeline", "sequence-to-sequence", "PSNR [dB]",
                           "setup, ms", "deghost_px", "region_dilation_px", "min_sequence_length",
                           "tDE by zone", "<th>swept</th>"})
    EXPECT_NE(html.find(text), std::string::npos) << text;

  // Every image is an embedded PNG/JPEG that decodes; nothing points at the network.
  const std::vector<std::string> sources = ImageSources(html);
  EXPECT_EQ(static_cast<int>(sources.size()), summary.images);
  // plot + timeline + legend + per frame (truth + 2 modes + 2 heat maps).
  EXPECT_EQ(summary.images, 3 + 5 * static_cast<int>(summary.frames.size()));
  for (const std::string& src : sources) {
    const cv::Mat image = DecodeDataUri(src);
    ASSERT_FALSE(image.empty()) << src.substr(0, 60);
    EXPECT_GT(image.cols, 1);
  }
  // No URL outside the data: URIs (whose base64 may spell "http" by chance).
  std::string text = html;
  for (const std::string& src : sources) text.replace(text.find(src), src.size(), "");
  EXPECT_EQ(text.find("http"), std::string::npos);
  EXPECT_EQ(text.find("url("), std::string::npos);
  EXPECT_EQ(html.find("src=\"file"), std::string::npos);

  // Strings from inputs (title, plan database, plan and synth options) are escaped.
  EXPECT_NE(html.find("Run &lt;1&gt; &amp; &quot;two&quot;"), std::string::npos);
  EXPECT_EQ(html.find("Run <1>"), std::string::npos);
  EXPECT_NE(html.find("/abs/db&lt;&amp;&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<i>escaped</i>"), std::string::npos);
  EXPECT_EQ(html.find("<b>bold</b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;bold&lt;/b&gt; &amp; &quot;quoted&quot;"), std::string::npos);

  // Automatic frames: 4 evenly spaced of 6 (0, 2, 3, 5) plus the worst full PSNR frame.
  for (const int t : {0, 2, 3, 5})
    EXPECT_NE(std::find(summary.frames.begin(), summary.frames.end(), t), summary.frames.end()) << t;
  EXPECT_NE(html.find("(lowest full PSNR)"), std::string::npos);

  // Share: 3 of 6 frames sequence-to-sequence.
  EXPECT_NE(html.find("3 (50.0%)"), std::string::npos);

  // Atomic write: nothing but report.html in the folder.
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(out.parent_path())) files.push_back(entry.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].filename(), "report.html");
}

TEST_F(ReportTest, BestModePerColumnIsHighlighted) {
  const fs::path out = *dir_ / "best.html";
  WriteReport(ReportOptions{}, InputsOf(*fixture_), out);
  const std::string html = ReadFileToString(out);
  // full is 1 px off, static 3 px off and noisy: full wins PSNR and SSIM.
  const size_t full_row = html.find("<tr><td><b>full</b>");
  const size_t static_row = html.find("<tr><td><b>static</b>");
  ASSERT_NE(full_row, std::string::npos);
  ASSERT_NE(static_row, std::string::npos);
  const std::string full = html.substr(full_row, html.find("</tr>", full_row) - full_row);
  const std::string stat = html.substr(static_row, html.find("</tr>", static_row) - static_row);
  const auto count = [](const std::string& s) {
    int n = 0;
    for (size_t at = s.find("num best"); at != std::string::npos; at = s.find("num best", at + 1)) ++n;
    return n;
  };
  EXPECT_GE(count(full), 2);
  EXPECT_EQ(count(full) + count(stat), 6);  // one best per metric column
  // The columns of the detail and perceptual metrics; the fixture's truth has no head masks.
  EXPECT_NE(html.find("<th>detail ratio</th>"), std::string::npos);
  EXPECT_NE(html.find("<th>FLIP</th>"), std::string::npos);
  EXPECT_NE(html.find("no head_masks/"), std::string::npos);
  EXPECT_EQ(full.find("<td class=\"num"), full.find("<td class=\"num best\""));  // PSNR column
}

TEST_F(ReportTest, ReadsPerFrameCsvsWrittenBeforeTheDetailAndFlipColumns) {
  const fs::path dir = *dir_ / "old_csv";
  const testing::ReportFixture fx = testing::MakeReportFixture(dir, 4, {96, 72});
  // Keep the first five columns of every per-frame CSV, as `vbc eval` wrote them before.
  for (const auto& [name, folder] : fx.results) {
    const fs::path csv = fx.eval / ("per_frame_" + name + ".csv");
    std::string old;
    for (const std::string& line : SplitString(ReadFileToString(csv), '\n')) {
      if (line.empty()) continue;
      std::vector<std::string> cells = SplitString(line, ',');
      cells.resize(5);
      old += fmt::format("{}\n", fmt::join(cells, ","));
    }
    WriteBytesAtomically(csv, old);
  }
  WriteReport(ReportOptions{}, InputsOf(fx), dir / "r.html");
  EXPECT_NE(ReadFileToString(dir / "r.html").find("<th>FLIP</th>"), std::string::npos);
}

TEST_F(ReportTest, ExplicitFramesAndMissingOptionalInputsAreNoted) {
  const fs::path dir = *dir_ / "missing";
  const testing::ReportFixture fx =
      testing::MakeReportFixture(dir, 4, {96, 72}, /*static_summary=*/false);
  ReportOptions options;
  options.frames = {1, 3};
  ReportInputs inputs = InputsOf(fx);
  inputs.plan.clear();
  const ReportSummary summary = WriteReport(options, inputs, dir / "r.html");
  EXPECT_EQ(summary.frames, (std::vector<int>{1, 3}));
  const std::string html = ReadFileToString(dir / "r.html");
  EXPECT_NE(html.find("No plan given"), std::string::npos);
  EXPECT_NE(html.find("no summary.json in"), std::string::npos);
  EXPECT_NE(html.find("<h3>Frame 3"), std::string::npos);
  EXPECT_EQ(html.find("<h3>Frame 0"), std::string::npos);
  EXPECT_EQ(summary.notes.size(), 2u);
  for (const std::string& src : ImageSources(html)) EXPECT_FALSE(DecodeDataUri(src).empty());

  options.frames = {4};
  EXPECT_NE(InputErrorMessage([&] { WriteReport(options, inputs, dir / "r.html"); }).find("frame 4"),
            std::string::npos);
}

TEST_F(ReportTest, MissingRequiredInputsNameTheFile) {
  ReportInputs inputs = InputsOf(*fixture_);
  inputs.eval_dir = *dir_ / "no_such_eval";
  std::string message = InputErrorMessage([&] { WriteReport({}, inputs, *dir_ / "x.html"); });
  EXPECT_NE(message.find("no_such_eval"), std::string::npos) << message;

  const fs::path empty_eval = *dir_ / "empty_eval";
  fs::create_directories(empty_eval);
  inputs.eval_dir = empty_eval;
  message = InputErrorMessage([&] { WriteReport({}, inputs, *dir_ / "x.html"); });
  EXPECT_NE(message.find((empty_eval / "summary.json").string()), std::string::npos) << message;

  inputs = InputsOf(*fixture_);
  inputs.truth = *dir_ / "no_such_truth";
  message = InputErrorMessage([&] { WriteReport({}, inputs, *dir_ / "x.html"); });
  EXPECT_NE(message.find("no_such_truth"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(*dir_ / "x.html"));

  ReportOptions bad;
  bad.tile_height = 5;
  message = InputErrorMessage([&] { WriteReport(bad, InputsOf(*fixture_), *dir_ / "x.html"); });
  EXPECT_NE(message.find("tile_height = 5"), std::string::npos) << message;
}

}  // namespace
}  // namespace vbc
