#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal, so that
// scripts and logs get clean output.

#include <chrono>
#include <cstddef>
#include <string>

namespace earshot::tools {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(std::size_t done);
  void finish();  // clears the line

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace earshot::tools
