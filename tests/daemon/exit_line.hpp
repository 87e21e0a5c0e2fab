#pragma once
// earshotd's statistics line at exit, parsed for the daemon's tests:
//   earshotd: 34 frames, 12 hops dropped, 0 chunks dropped, 0 xruns, 0 frames lost,
//   0 frames not published; max backlog 16384 frames; processing per frame p50 0.44 ms,
//   p99 0.54 ms, max 251.30 ms

#include <string>

namespace earshot::testing {

struct ExitLine {
  bool found = false;  // false: no such line in the text (every count then -1)
  long frames = -1, hops_dropped = -1, chunks_dropped = -1, xruns = -1, frames_lost = -1,
       frames_unpublished = -1;
  double max_backlog_frames = -1;
  double slowest_frame_s = -1;  // the "max" processing time
};

ExitLine parse_exit_line(const std::string& stderr_text);

// The most frames a worker that skips to the newest window can leave waiting: that window
// (2 hops), the hop being assembled, and what arrives during its slowest frame. A worker
// that did not skip would let the backlog grow to the ring's size.
double skipping_backlog_bound_frames(double slowest_frame_s);

}  // namespace earshot::testing
