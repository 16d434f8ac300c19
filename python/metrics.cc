// vbc.read_metrics: the per-frame metrics `vbc eval` wrote (per_frame_<mode>.csv, summary.json).
#include "vbc/eval/per_frame_csv.h"
#include "vbc/util/exception.h"
#include "vbc_python.h"

namespace vbc::python {
namespace fs = std::filesystem;
namespace {

// {mode: {column: float64 array, one value per frame, NaN where the CSV is empty}}; `frame` as
// int64.
py::dict ReadMetrics(py::handle path_arg) {
  const fs::path path = PathArg(path_arg);
  const fs::path summary_file = fs::is_directory(path) ? path / "summary.json" : path;
  std::vector<std::pair<std::string, PerFrameMetrics>> modes;
  {
    py::gil_scoped_release release;
    if (!fs::exists(summary_file))
      throw InputError(summary_file.string(), "",
                       "missing: read_metrics reads a vbc eval folder or its summary.json");
    const Json summary = ReadJsonFile(summary_file);
    if (!summary.contains("modes") || !summary["modes"].is_object())
      throw InputError(summary_file.string(), "", "no 'modes' object: not a vbc eval summary");
    for (const auto& [mode, unused] : summary["modes"].items())
      modes.emplace_back(
          mode, ReadPerFrameMetrics(summary_file.parent_path() / ("per_frame_" + mode + ".csv")));
  }
  py::dict result;
  for (const auto& [mode, metrics] : modes) {
    py::dict columns;
    for (size_t c = 0; c < metrics.columns.size(); ++c) {
      const std::vector<double>& values = metrics.values[c];
      if (metrics.columns[c] == "frame") {
        py::array_t<int64_t> frames(static_cast<py::ssize_t>(values.size()));
        for (size_t i = 0; i < values.size(); ++i)
          frames.mutable_data()[i] = static_cast<int64_t>(values[i]);
        columns[py::str(metrics.columns[c])] = frames;
      } else {
        columns[py::str(metrics.columns[c])] =
            py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
      }
    }
    result[py::str(mode)] = columns;
  }
  return result;
}

}  // namespace

void BindMetrics(py::module_& m) {
  m.def("read_metrics", &ReadMetrics, py::arg("path"),
        "Per-frame metrics of a `vbc eval` folder (or its summary.json): {mode: {column: numpy "
        "array}}, "
        "columns as in per_frame_<mode>.csv (frame (int64), psnr, ssim, tof, tde, detail_ratio, "
        "flip, "
        "head_psnr, head_ssim, head_detail_ratio; float64, NaN where a frame has no value). The "
        "means are "
        "in summary.json.");
}

}  // namespace vbc::python
