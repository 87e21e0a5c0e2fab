#include "earshot/daemon/jsonl_sink.hpp"

#include <cinttypes>
#include <utility>

#include "earshot/io/standard_streams.hpp"

namespace earshot::daemon {

void JsonlSink::publish(const FrameResult& frame, double time_s) {
  if (failed()) return;
  std::fprintf(out_, "{\"frame_index\": %" PRIu64 ", \"time\": %.6f, %s\"sources\": [",
               frame.frame_index, time_s, frame.base_frame ? "\"frame\": \"base\", " : "");
  const std::size_t count = reported_source_count(frame);
  for (std::size_t k = 0; k < count; ++k) {
    const ReportedSource s = reported_source(frame, k);
    std::fprintf(out_, "%s{\"azimuth_deg\": %.1f, \"likelihood\": %.4f", k == 0 ? "" : ", ",
                 azimuth_to_tenths(s.azimuth_deg), static_cast<double>(s.score));
    if (frame.tracked) {
      std::fprintf(out_, ", \"track_id\": %" PRIu32 ", \"state\": \"%s\", \"velocity_deg_s\": %.1f",
                   s.track_id, s.state, s.velocity_deg_s);
    }
    std::fprintf(out_, "}");
  }
  std::fprintf(out_, "]");
  // Only on frames the signal gate kept from the method: why they have no source.
  if (frame.gate.verdict == GateVerdict::quiet) std::fprintf(out_, ", \"gate\": \"quiet\"");
  if (frame.gate.verdict == GateVerdict::dead_channel) {
    std::fprintf(out_, ", \"gate\": \"dead channel\", \"channel\": %zu", frame.gate.channel);
  }
  std::fprintf(out_, "}\n");
  std::string why = io::flush_failure(out_);
  if (why.empty()) {
    lines_.fetch_add(1);
    return;
  }
  failure_ = std::move(why);
  failed_.store(true, std::memory_order_release);
}

}  // namespace earshot::daemon
