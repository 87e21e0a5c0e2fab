#pragma once
// Command-line checks that CLI11 lacks, shared by earshot and earshotd (header only: the
// programs link CLI11, the io library does not).

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

namespace earshot::io {

// A finite number. CLI::Range and CLI::NonNegativeNumber let NaN through (every
// comparison with it is false); combine them with this: `CLI::Range(0.0, 1.0) & kFinite`.
inline const CLI::Validator kFinite(
    [](const std::string& text) {
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      const bool whole = !text.empty() && end == text.c_str() + text.size();
      return whole && std::isfinite(value) ? std::string() : std::string("not a finite number");
    },
    "FINITE");

}  // namespace earshot::io
