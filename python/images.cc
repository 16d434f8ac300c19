// vbc.read_image: an image file (PNG, JPEG, ...) as a numpy array, e.g. a frame `vbc synth` wrote.
#include <opencv2/imgcodecs.hpp>

#include "vbc/util/exception.h"
#include "vbc_python.h"

namespace vbc::python {
namespace {

py::array_t<uint8_t> ReadImage(py::handle path_arg) {
  const std::filesystem::path path = PathArg(path_arg);
  cv::Mat image;
  {
    py::gil_scoped_release release;
    if (!std::filesystem::is_regular_file(path))
      throw InputError(path.string(), "", "no such image file");
    image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  }
  if (image.empty()) throw InputError(path.string(), "", "cannot decode the image");
  if (image.depth() != CV_8U)
    throw InputError(path.string(), "", "not an 8-bit image (read_image reads 8 bits per channel)");
  return ImageToNumpy(image);
}

}  // namespace

void BindImages(py::module_& m) {
  m.def(
      "read_image", &ReadImage, py::arg("path"),
      "An 8-bit image file as a numpy uint8 array: H x W (grey), H x W x 3 (RGB) or H x W x 4 "
      "(RGBA), "
      "channels in RGB(A) order as vbc.synthesize returns them. vbc.Error naming the file when it "
      "is missing or cannot be decoded.");
}

}  // namespace vbc::python
