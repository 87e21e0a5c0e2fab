#include "daemon/exit_line.hpp"

#include <cmath>
#include <regex>

namespace earshot::testing {

ExitLine parse_exit_line(const std::string& stderr_text) {
  static const std::regex line(
      R"(earshotd: (\d+) frames, (\d+) hops dropped, (\d+) chunks dropped, (\d+) xruns, )"
      R"((\d+) frames lost, (\d+) frames not published; max backlog (\d+) frames; )"
      R"(processing per frame p50 [0-9.]+ ms, p99 [0-9.]+ ms, max ([0-9.]+) ms)");
  ExitLine parsed;
  std::smatch m;
  if (!std::regex_search(stderr_text, m, line)) return parsed;
  parsed.found = true;
  parsed.frames = std::stol(m[1]);
  parsed.hops_dropped = std::stol(m[2]);
  parsed.chunks_dropped = std::stol(m[3]);
  parsed.xruns = std::stol(m[4]);
  parsed.frames_lost = std::stol(m[5]);
  parsed.frames_unpublished = std::stol(m[6]);
  parsed.max_backlog_frames = std::stod(m[7]);
  parsed.slowest_frame_s = std::stod(m[8]) / 1e3;
  return parsed;
}

double skipping_backlog_bound_frames(double slowest_frame_s) {
  constexpr double kHop = 4096, kRateHz = 48000;
  return (3 + std::ceil(slowest_frame_s * kRateHz / kHop)) * kHop;
}

}  // namespace earshot::testing
