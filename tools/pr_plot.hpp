#pragma once
// Precision/recall curves as a standalone SVG: one line per method, the best-F1 point
// marked, a legend with the average precision.

#include <filesystem>
#include <string>
#include <vector>

#include "earshot/core/evaluation.hpp"

namespace earshot::tools {

struct NamedCurve {
  std::string name;
  PrecisionRecallCurve curve;
};

// Written atomically (temporary file, then rename). Throws io::FileError.
void write_pr_plot_svg(const std::filesystem::path& path, const std::vector<NamedCurve>& curves,
                       const std::string& title);

}  // namespace earshot::tools
