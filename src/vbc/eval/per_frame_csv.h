// per_frame_<mode>.csv, as `vbc eval` writes it (eval_outputs.h; docs/formats.md), read back for
// `vbc report` and the Python module's read_metrics.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vbc {

// The columns of a per-frame CSV by header name, one value per row (frame), NaN for empty cells.
struct PerFrameMetrics {
  std::vector<std::string> columns;         // the header, in file order
  std::vector<std::vector<double>> values;  // values[c][row]

  int frames() const { return values.empty() ? 0 : static_cast<int>(values[0].size()); }
  // The column named `name`, or nullptr when the file has none (CSVs written before it existed).
  const std::vector<double>* Column(const std::string& name) const;
};

// InputError naming the file and line: missing, no header, a row of another column count, a cell
// that is no number, or none of the `required` columns.
PerFrameMetrics ReadPerFrameMetrics(const std::filesystem::path& file,
                                    const std::vector<std::string>& required = {"frame"});

}  // namespace vbc
