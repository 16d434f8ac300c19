#include "vbc/eval/per_frame_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <sstream>

#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace fs = std::filesystem;

const std::vector<double>* PerFrameMetrics::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? nullptr : &values[it - columns.begin()];
}

PerFrameMetrics ReadPerFrameMetrics(const fs::path& file,
                                    const std::vector<std::string>& required) {
  if (!fs::exists(file))
    throw InputError(file.string(), "", "missing per-frame metrics (vbc eval)");
  std::istringstream in(ReadFileToString(file));
  std::string line;
  if (!std::getline(in, line)) throw InputError(file.string(), "line 1", "header expected");
  PerFrameMetrics metrics;
  metrics.columns = SplitString(Trim(line), ',');
  metrics.values.resize(metrics.columns.size());
  for (const std::string& name : required) {
    if (!metrics.Column(name))
      throw InputError(file.string(), "line 1",
                       fmt::format("header with a '{}' column expected", name));
  }
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (Trim(line).empty()) continue;
    const std::vector<std::string> cells = SplitString(Trim(line), ',');
    if (cells.size() != metrics.columns.size())
      throw InputError(file.string(), fmt::format("line {}", line_no),
                       fmt::format("{} columns expected", metrics.columns.size()));
    for (size_t c = 0; c < cells.size(); ++c) {
      try {
        metrics.values[c].push_back(cells[c].empty() ? std::numeric_limits<double>::quiet_NaN()
                                                     : std::stod(cells[c]));
      } catch (const std::exception&) {
        throw InputError(file.string(), fmt::format("line {}", line_no),
                         "number expected: " + cells[c]);
      }
    }
  }
  return metrics;
}

}  // namespace vbc
