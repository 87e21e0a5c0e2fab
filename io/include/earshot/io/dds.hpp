#pragma once
// A thin RAII layer over Cyclone DDS's C API: entities deleted with their owner, QoS
// built in one expression, and failures thrown as DdsError naming what failed.
// Only this header and its .cpp see dds.h's details besides the typed endpoints.

#include <dds/dds.h>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace earshot::io::dds {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws DdsError("<what>: <Cyclone's reason>") when `result` is an error code.
dds_entity_t check(dds_entity_t result, const std::string& what);

// A participant in `domain_id` (-1: Cyclone's default, from CYCLONEDDS_URI or 0); throws
// DdsError naming the domain.
dds_entity_t create_participant(int domain_id);

// Owns a participant, topic, reader, writer, waitset or condition; dds_delete frees it
// and (for a participant) everything it created.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = other.handle_;
      other.handle_ = 0;
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  void reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;

  // Reliable; a writer waits at most `max_blocking` (keep-last never waits in practice).
  Qos& reliable(dds_duration_t max_blocking = DDS_MSECS(1));
  Qos& best_effort();
  Qos& keep_last(int depth);
  // Late joiners get the last `depth` samples: Cyclone serves them from the durability
  // service's history, not from `history`, so both are set.
  Qos& transient_local(int depth);
  Qos& lifespan(dds_duration_t duration);
  // Free-form bytes other participants see in discovery; nothing when empty.
  Qos& user_data(const std::string& text);

  const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

// Takes every sample waiting on `reader` (loaned, in batches; never blocks) and calls
// visit(sample, info) on each, valid data or not; the loans go back even if visit throws.
template <typename Visit>
void take_each(dds_entity_t reader, Visit&& visit) {
  constexpr std::size_t kBatch = 32;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  while (true) {
    const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) return;
    struct Loan {
      dds_entity_t reader;
      void** samples;
      dds_return_t n;
      ~Loan() { dds_return_loan(reader, samples, n); }
    } loan{reader, samples, n};
    for (dds_return_t k = 0; k < n; ++k) visit(samples[k], infos[k]);
    if (static_cast<std::size_t>(n) < kBatch) return;
  }
}

// A topic `name` of `type` on `participant`; throws DdsError naming the topic.
Entity create_topic(dds_entity_t participant, const dds_topic_descriptor_t* type,
                    const std::string& name);

// Waits until `writer` has at least `count` matched readers, or `timeout`; true if so.
bool wait_for_readers(dds_entity_t writer, std::uint32_t count, dds_duration_t timeout);

}  // namespace earshot::io::dds
