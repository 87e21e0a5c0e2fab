#include "earshot/io/dds_topics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "earshot/io/dds_discovery.hpp"
#include "earshot_msgs.h"

namespace earshot::io {

namespace {

using DetectionsMsg = earshot_msgs_msg_dds__Detections_;
using SourceMsg = earshot_msgs_msg_dds__Source_;
using LikelihoodMsg = earshot_msgs_msg_dds__LikelihoodMap_;
using StatusMsg = earshot_msgs_msg_dds__Status_;
using HeaderMsg = std_msgs_msg_dds__Header_;

constexpr float kRadiansPerDegree = static_cast<float>(std::numbers::pi / 180.0);

// The header fields point into `frame_id` (not copied: dds_write serializes at once).
void fill_header(HeaderMsg& msg, const DdsHeader& header) {
  msg.stamp.sec = header.sec;
  msg.stamp.nanosec = header.nanosec;
  msg.frame_id = const_cast<char*>(header.frame_id.c_str());
}

DdsHeader read_header(const HeaderMsg& msg) {
  return {msg.stamp.sec, msg.stamp.nanosec, msg.frame_id ? msg.frame_id : ""};
}

void write_or_throw(dds_entity_t writer, const void* message, const char* topic) {
  dds::check(dds_write(writer, message), std::string("DDS: cannot write on ") + topic);
}

}  // namespace

std::string dds_topic_name(const std::string& prefix, const std::string& name) {
  return "rt/" + prefix + "/" + name;
}

bool is_valid_topic_prefix(const std::string& prefix) {
  return !prefix.empty() && prefix.front() != '/' && prefix.back() != '/' &&
         prefix.find("//") == std::string::npos &&
         prefix.find_first_not_of(
             "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_/") ==
             std::string::npos;
}

DdsHeader header_at(double time_s, const std::string& frame_id) {
  DdsHeader header;
  const double whole = std::floor(time_s);
  header.sec = static_cast<std::int32_t>(whole);
  header.nanosec = static_cast<std::uint32_t>(std::llround((time_s - whole) * 1e9));
  if (header.nanosec >= 1'000'000'000u) {
    header.sec += 1;
    header.nanosec -= 1'000'000'000u;
  }
  header.frame_id = frame_id;
  return header;
}

// ---------------------------------------------------------------- publisher

struct DdsPublisher::Impl {
  DdsSettings settings;
  dds::Entity participant;
  dds::Entity detections_topic, likelihood_topic, status_topic;
  dds::Entity detections_writer, likelihood_writer, status_writer;
  // Kept between frames so publishing a frame allocates nothing.
  DdsHeader header, base_header;  // the array's frame id, the base's
  std::vector<SourceMsg> sources;
  std::vector<float> likelihood;
  std::optional<PublicationWatch> others;
};

DdsPublisher::DdsPublisher(const DdsSettings& settings) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.settings = settings;
  s.participant = dds::Entity(dds::create_participant(settings.domain_id));
  const dds_entity_t pp = s.participant.get();
  const std::string prefix = settings.topic_prefix;
  s.detections_topic = dds::create_topic(pp, &earshot_msgs_msg_dds__Detections__desc,
                                         dds_topic_name(prefix, "detections"));
  s.status_topic =
      dds::create_topic(pp, &earshot_msgs_msg_dds__Status__desc, dds_topic_name(prefix, "status"));

  dds::Qos detections_qos;
  detections_qos.reliable()
      .keep_last(settings.depth)
      .lifespan(DDS_SECS(1))
      .user_data(settings.instance);
  s.detections_writer = dds::Entity(
      dds::check(dds_create_writer(pp, s.detections_topic.get(), detections_qos.get(), nullptr),
                 "DDS: cannot create the detections writer"));
  dds::Qos status_qos;
  status_qos.reliable().keep_last(1).transient_local(1).user_data(settings.instance);
  s.status_writer =
      dds::Entity(dds::check(dds_create_writer(pp, s.status_topic.get(), status_qos.get(), nullptr),
                             "DDS: cannot create the status writer"));
  if (settings.likelihood) {
    s.likelihood_topic = dds::create_topic(pp, &earshot_msgs_msg_dds__LikelihoodMap__desc,
                                           dds_topic_name(prefix, "likelihood"));
    dds::Qos likelihood_qos;
    likelihood_qos.best_effort().keep_last(1).user_data(settings.instance);
    s.likelihood_writer = dds::Entity(
        dds::check(dds_create_writer(pp, s.likelihood_topic.get(), likelihood_qos.get(), nullptr),
                   "DDS: cannot create the likelihood writer"));
  }
  s.others.emplace(pp, dds_topic_name(prefix, "detections"));
  s.header.frame_id = settings.frame_id;
  s.base_header.frame_id = settings.base_frame_id;
  s.sources.resize(std::max(std::tuple_size_v<decltype(FrameResult::predictions)>,
                            std::tuple_size_v<decltype(FrameResult::tracks)>));
  s.likelihood.resize(kAzimuthBins);
}

DdsPublisher::~DdsPublisher() = default;

dds_entity_t DdsPublisher::participant() const { return impl_->participant.get(); }

dds_entity_t DdsPublisher::detections_writer() const { return impl_->detections_writer.get(); }

std::vector<std::string> DdsPublisher::other_publishers() { return impl_->others->others(); }
dds_entity_t DdsPublisher::status_writer() const { return impl_->status_writer.get(); }

bool DdsPublisher::wait_for_subscriber(double timeout_s) const {
  return dds::wait_for_readers(detections_writer(), 1,
                               static_cast<dds_duration_t>(timeout_s * 1e9));
}

void DdsPublisher::flush(double timeout_s) const {
  const auto timeout = static_cast<dds_duration_t>(timeout_s * 1e9);
  // A timeout only means a reader was slow: nothing to report at shutdown.
  (void)dds_wait_for_acks(detections_writer(), timeout);
  (void)dds_wait_for_acks(status_writer(), timeout);
}

void DdsPublisher::publish(const FrameResult& frame, double time_s) {
  Impl& s = *impl_;
  const DdsHeader stamp = header_at(time_s, {});
  s.header.sec = s.base_header.sec = stamp.sec;
  s.header.nanosec = s.base_header.nanosec = stamp.nanosec;
  DetectionsMsg msg{};
  fill_header(msg.header, frame.base_frame ? s.base_header : s.header);
  msg.frame_index = frame.frame_index;
  const std::size_t count = reported_source_count(frame);
  for (std::size_t k = 0; k < count; ++k) {
    const ReportedSource r = reported_source(frame, k);
    // The state names are string literals: the message points at them, nothing is copied.
    s.sources[k] = {static_cast<float>(r.azimuth_deg) * kRadiansPerDegree,
                    0.0f,
                    r.score,
                    r.track_id,
                    const_cast<char*>(r.state),
                    static_cast<float>(r.velocity_deg_s) * kRadiansPerDegree};
  }
  msg.sources._length = msg.sources._maximum = static_cast<std::uint32_t>(count);
  msg.sources._buffer = s.sources.data();
  msg.sources._release = false;
  write_or_throw(s.detections_writer.get(), &msg, "detections");

  if (s.likelihood_writer.get() > 0) {
    LikelihoodMsg map{};
    fill_header(map.header, s.header);  // the map's bins are always the array's azimuths
    map.frame_index = frame.frame_index;
    map.azimuth_min = 0.0f;  // bin i is azimuth i degrees (docs/DESIGN.md)
    map.azimuth_increment = kRadiansPerDegree;
    std::copy(frame.likelihood.begin(), frame.likelihood.end(), s.likelihood.begin());
    map.likelihood._length = map.likelihood._maximum = kAzimuthBins;
    map.likelihood._buffer = s.likelihood.data();
    map.likelihood._release = false;
    write_or_throw(s.likelihood_writer.get(), &map, "likelihood");
  }
}

void DdsPublisher::publish(const DdsDetections& message) {
  DetectionsMsg msg{};
  fill_header(msg.header, message.header);
  msg.frame_index = message.frame_index;
  std::vector<SourceMsg> sources;
  for (const DdsSource& src : message.sources) {
    sources.push_back({src.azimuth, src.elevation, src.likelihood, src.track_id,
                       const_cast<char*>(src.state.c_str()), src.azimuth_velocity});
  }
  msg.sources._length = msg.sources._maximum = static_cast<std::uint32_t>(sources.size());
  msg.sources._buffer = sources.data();
  msg.sources._release = false;
  write_or_throw(impl_->detections_writer.get(), &msg, "detections");
}

void DdsPublisher::publish(const DdsStatus& status) {
  StatusMsg msg{};
  fill_header(msg.header, status.header);
  msg.state = const_cast<char*>(status.state.c_str());
  msg.frames_processed = status.frames_processed;
  msg.hops_dropped = status.hops_dropped;
  msg.xruns = status.xruns;
  msg.latency_p50_ms = status.latency_p50_ms;
  msg.latency_p99_ms = status.latency_p99_ms;
  msg.model = const_cast<char*>(status.model.c_str());
  msg.instance = const_cast<char*>(status.instance.c_str());
  msg.health = const_cast<char*>(status.health.c_str());
  msg.frame = const_cast<char*>(status.frame.c_str());
  write_or_throw(impl_->status_writer.get(), &msg, "status");
}

// ---------------------------------------------------------------- subscriber

struct DdsSubscriber::Impl {
  dds::Entity participant;
  dds::Entity detections_topic, likelihood_topic, status_topic;
  dds::Entity detections_reader, likelihood_reader, status_reader;
  dds::Entity waitset;
  std::map<dds_instance_handle_t, std::string> publishers;  // writer handle -> name

  // The name of the writer of a sample: its user data, else its GUID; asked once per writer.
  const std::string& publisher_of(dds_instance_handle_t writer) {
    auto it = publishers.find(writer);
    if (it != publishers.end()) return it->second;
    std::string name = "a writer gone before it was named";
    if (dds_builtintopic_endpoint_t* endpoint =
            dds_get_matched_publication_data(detections_reader.get(), writer)) {
      name = user_data_text(endpoint->qos);
      if (name.empty()) name = "writer " + guid_text(endpoint->key);
      dds_builtintopic_free_endpoint(endpoint);
    }
    return publishers.emplace(writer, name).first->second;
  }
};

DdsSubscriber::DdsSubscriber(const DdsSettings& settings, int queue_depth)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.participant = dds::Entity(dds::create_participant(settings.domain_id));
  const dds_entity_t pp = s.participant.get();
  const std::string& prefix = settings.topic_prefix;
  s.detections_topic = dds::create_topic(pp, &earshot_msgs_msg_dds__Detections__desc,
                                         dds_topic_name(prefix, "detections"));
  s.likelihood_topic = dds::create_topic(pp, &earshot_msgs_msg_dds__LikelihoodMap__desc,
                                         dds_topic_name(prefix, "likelihood"));
  s.status_topic =
      dds::create_topic(pp, &earshot_msgs_msg_dds__Status__desc, dds_topic_name(prefix, "status"));

  dds::Qos detections_qos;
  detections_qos.reliable().keep_last(queue_depth);
  dds::Qos likelihood_qos;
  likelihood_qos.best_effort().keep_last(queue_depth);
  dds::Qos status_qos;
  status_qos.reliable().keep_last(16).transient_local(1);
  auto reader = [&](const dds::Entity& topic, const dds::Qos& qos, const char* what) {
    return dds::Entity(dds::check(dds_create_reader(pp, topic.get(), qos.get(), nullptr),
                                  std::string("DDS: cannot create the ") + what + " reader"));
  };
  s.detections_reader = reader(s.detections_topic, detections_qos, "detections");
  s.likelihood_reader = reader(s.likelihood_topic, likelihood_qos, "likelihood");
  s.status_reader = reader(s.status_topic, status_qos, "status");

  // A waitset on data arriving (listeners can miss what came before they were set).
  s.waitset = dds::Entity(dds::check(dds_create_waitset(pp), "DDS: cannot create a waitset"));
  for (const dds::Entity* r : {&s.detections_reader, &s.likelihood_reader, &s.status_reader}) {
    dds_set_status_mask(r->get(), DDS_DATA_AVAILABLE_STATUS);
    dds::check(dds_waitset_attach(s.waitset.get(), r->get(), r->get()),
               "DDS: cannot attach a reader to the waitset");
  }
}

DdsSubscriber::~DdsSubscriber() = default;

dds_entity_t DdsSubscriber::detections_reader() const { return impl_->detections_reader.get(); }

void DdsSubscriber::wait(std::int64_t timeout_ns) {
  dds_waitset_wait(impl_->waitset.get(), nullptr, 0, timeout_ns);
  // Names are looked up while the writers are matched: a writer that sends a last frame
  // and goes could not be asked after its sample is taken.
  dds_instance_handle_t writers[16];
  const dds_return_t n = dds_get_matched_publications(impl_->detections_reader.get(), writers, 16);
  for (dds_return_t k = 0; k < std::min<dds_return_t>(n, 16); ++k) {
    (void)impl_->publisher_of(writers[k]);
  }
}

namespace {

// Takes every valid sample with a loan and converts it with `convert(message, info)`.
template <typename Msg, typename Out, typename Convert>
std::vector<Out> take_all(dds_entity_t reader, Convert convert) {
  std::vector<Out> out;
  dds::take_each(reader, [&](const void* sample, const dds_sample_info_t& info) {
    if (info.valid_data) out.push_back(convert(*static_cast<const Msg*>(sample), info));
  });
  return out;
}

}  // namespace

std::vector<DdsDetections> DdsSubscriber::take_detections() {
  return take_all<DetectionsMsg, DdsDetections>(
      impl_->detections_reader.get(),
      [this](const DetectionsMsg& m, const dds_sample_info_t& info) {
        DdsDetections d;
        d.publisher = impl_->publisher_of(info.publication_handle);
        d.header = read_header(m.header);
        d.frame_index = m.frame_index;
        for (std::uint32_t k = 0; k < m.sources._length; ++k) {
          const SourceMsg& s = m.sources._buffer[k];
          d.sources.push_back({s.azimuth, s.elevation, s.likelihood, s.track_id,
                               s.state != nullptr ? s.state : "", s.azimuth_velocity});
        }
        return d;
      });
}

std::vector<DdsLikelihoodMap> DdsSubscriber::take_likelihood() {
  return take_all<LikelihoodMsg, DdsLikelihoodMap>(
      impl_->likelihood_reader.get(), [](const LikelihoodMsg& m, const dds_sample_info_t&) {
        DdsLikelihoodMap map;
        map.header = read_header(m.header);
        map.frame_index = m.frame_index;
        map.azimuth_min = m.azimuth_min;
        map.azimuth_increment = m.azimuth_increment;
        map.likelihood.assign(m.likelihood._buffer, m.likelihood._buffer + m.likelihood._length);
        return map;
      });
}

std::vector<DdsStatus> DdsSubscriber::take_status() {
  return take_all<StatusMsg, DdsStatus>(impl_->status_reader.get(),
                                        [](const StatusMsg& m, const dds_sample_info_t&) {
                                          DdsStatus s;
                                          s.header = read_header(m.header);
                                          s.state = m.state ? m.state : "";
                                          s.frames_processed = m.frames_processed;
                                          s.hops_dropped = m.hops_dropped;
                                          s.xruns = m.xruns;
                                          s.latency_p50_ms = m.latency_p50_ms;
                                          s.latency_p99_ms = m.latency_p99_ms;
                                          s.model = m.model ? m.model : "";
                                          s.instance = m.instance ? m.instance : "";
                                          s.health = m.health ? m.health : "";
                                          s.frame = m.frame ? m.frame : "";
                                          return s;
                                        });
}

}  // namespace earshot::io
