#pragma once
// Command-line checks that CLI11 lacks, shared by earshot and earshotd (header only: the
// programs link CLI11, the io library does not).

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <system_error>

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

// A whole number from `least` to 2^64 - 1 (a count), with a message that says which bound
// it misses; CLI::PositiveNumber reports a floating-point range, and a value too large for
// 64 bits would otherwise be clamped without a word.
inline CLI::Validator count_at_least(std::uint64_t least) {
  return CLI::Validator(
      [least](const std::string& text) {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [stop, error] = std::from_chars(text.data(), end, value);
        if (error == std::errc::result_out_of_range) {
          return "'" + text + "' is out of range (at most 18446744073709551615)";
        }
        const bool whole = !text.empty() && error == std::errc() && stop == end;
        return whole && value >= least
                   ? std::string()
                   : "'" + text + "' is not a whole number of at least " + std::to_string(least);
      },
      "COUNT");
}
inline const CLI::Validator kPositiveCount = count_at_least(1);
inline const CLI::Validator kCount = count_at_least(0);  // 0 has a meaning of its own

}  // namespace earshot::io
