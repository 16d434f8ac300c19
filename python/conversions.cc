// Conversions between vbc's types and Python's: paths, JSON values, images.
#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"
#include "vbc_python.h"

namespace vbc::python {

std::filesystem::path PathArg(py::handle path) {
  return std::filesystem::path(py::module_::import("os").attr("fspath")(path).cast<std::string>());
}

py::object ToPython(const Json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

Json ToJson(py::handle object) {
  return Json::parse(py::module_::import("json").attr("dumps")(object).cast<std::string>());
}

py::array_t<uint8_t> ImageToNumpy(const cv::Mat& image) {
  VBC_CHECK_EQ(image.depth(), CV_8U);
  const int channels = image.channels();
  py::array_t<uint8_t> array = channels == 1
                                   ? py::array_t<uint8_t>({image.rows, image.cols})
                                   : py::array_t<uint8_t>({image.rows, image.cols, channels});
  cv::Mat out(image.rows, image.cols, image.type(), array.mutable_data());
  if (channels == 3) {
    cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
  } else if (channels == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2RGBA);
  } else {
    image.copyTo(out);
  }
  return array;
}

void BgraToRgba(const cv::Mat& bgra, uint8_t* rgba) {
  VBC_CHECK_EQ(bgra.type(), CV_8UC4);
  cv::Mat out(bgra.rows, bgra.cols, CV_8UC4, rgba);
  cv::cvtColor(bgra, out, cv::COLOR_BGRA2RGBA);
}

}  // namespace vbc::python
