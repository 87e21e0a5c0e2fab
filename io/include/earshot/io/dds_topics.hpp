#pragma once
// earshot's DDS topics (idl/earshot_msgs.idl, ROS 2 naming: rt/<prefix>/<name>):
//   detections  every frame, also frames with no source; reliable, keep-last `depth`,
//               volatile, 1 s lifespan (a late reader gets no stale frames)
//   likelihood  the 360-bin map of every frame (optional); best effort, keep-last 1
//   status      about 1 Hz and on state changes; reliable, transient-local, keep-last 1
// A reliable keep-last writer never waits for a slow reader (the oldest unacknowledged
// sample is dropped from its history), so publishing cannot stall the daemon.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "earshot/core/frame_pipeline.hpp"
#include "earshot/io/dds.hpp"

namespace earshot::io {

struct DdsSettings {
  int domain_id = -1;  // -1: Cyclone's default (CYCLONEDDS_URI, else 0)
  std::string topic_prefix = "earshot";
  std::string frame_id = "earshot_array";  // the array's (head's) frame
  // Detections of frames in the robot's base frame (FrameResult::base_frame) say this.
  std::string base_frame_id = "base_link";
  int depth = 4;  // history of the detections writer and of a reader's queue
  bool likelihood = false;
  // Who publishes ("earshotd@robot:1234"): the user data of every writer, so that other
  // participants can name it, and Status_.instance. Empty: none.
  std::string instance;
};

// "rt/<prefix>/<name>", as ROS 2 maps the topic /<prefix>/<name>.
std::string dds_topic_name(const std::string& prefix, const std::string& name);

// Whether `prefix` is a ROS 2 name that dds_topic_name can use: letters, digits, '_' and
// inner single '/'. The daemon and `earshot listen` refuse any other with
// kTopicPrefixRule.
bool is_valid_topic_prefix(const std::string& prefix);
inline constexpr const char* kTopicPrefixRule =
    "is not a ROS 2 name (letters, digits, '_', inner '/')";

struct DdsSource {
  float azimuth = 0;  // radians, (-pi, pi]
  float elevation = 0;
  float likelihood = 0;
  std::uint32_t track_id = 0;  // 0: a raw peak, untracked
  std::string state = "peak";  // "active", "coasting" (tracks) or "peak"
  float azimuth_velocity = 0;  // radians per second, counter-clockwise positive
};

struct DdsHeader {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  double seconds() const { return sec + nanosec * 1e-9; }
};

struct DdsDetections {
  DdsHeader header;
  std::uint64_t frame_index = 0;
  std::vector<DdsSource> sources;
  // Received only: the writer's instance (its user data), or its GUID when it has none;
  // tells the streams of two publishers apart.
  std::string publisher;
};

struct DdsLikelihoodMap {
  DdsHeader header;
  std::uint64_t frame_index = 0;
  float azimuth_min = 0;
  float azimuth_increment = 0;
  std::vector<float> likelihood;
};

struct DdsStatus {
  DdsHeader header;
  std::string state;
  std::uint64_t frames_processed = 0;
  std::uint64_t hops_dropped = 0;
  std::uint64_t xruns = 0;
  float latency_p50_ms = 0;
  float latency_p99_ms = 0;
  std::string model;
  std::string instance;  // DdsSettings::instance of the publisher
  // The microphones' health: "ok", "input silent", "channel 2 dead, channel 3 clipping".
  std::string health;
  // The frame the detections are in: "head", "base", or "head: " and why not the base.
  std::string frame;
};

DdsHeader header_at(double time_s, const std::string& frame_id);

class DdsPublisher {
 public:
  // Creates the participant and writers; throws dds::DdsError naming what failed.
  explicit DdsPublisher(const DdsSettings& settings);
  ~DdsPublisher();

  // One frame on detections (and likelihood when enabled). Called from one thread at a
  // time; no allocation (the messages' buffers are kept).
  void publish(const FrameResult& frame, double time_s);
  // Any message, for tests and tools (allocates).
  void publish(const DdsDetections& message);
  void publish(const DdsStatus& status);

  // Waits until a reader matches the detections topic, at most `timeout_s`; false when
  // none came (a replay's --wait-for-subscriber).
  bool wait_for_subscriber(double timeout_s) const;
  // Gives matched readers up to `timeout_s` to acknowledge the last detections and
  // status, before the participant goes away.
  void flush(double timeout_s) const;

  // The other writers of the detections topic that discovery knows now (another earshotd
  // on the same domain and prefix), by their instance; empty when this is the only one.
  std::vector<std::string> other_publishers();

  // The participant, for other endpoints of this process (the joint-state reader).
  dds_entity_t participant() const;
  dds_entity_t detections_writer() const;
  dds_entity_t status_writer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class DdsSubscriber {
 public:
  explicit DdsSubscriber(const DdsSettings& settings, int queue_depth = 256);
  ~DdsSubscriber();

  // Blocks until some topic has data, or `timeout_ns`.
  void wait(std::int64_t timeout_ns);
  std::vector<DdsDetections> take_detections();
  std::vector<DdsLikelihoodMap> take_likelihood();
  std::vector<DdsStatus> take_status();

  dds_entity_t detections_reader() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace earshot::io
