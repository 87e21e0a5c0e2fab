#include "earshot/io/dds.hpp"

#include <string>

namespace earshot::io::dds {

dds_entity_t check(dds_entity_t result, const std::string& what) {
  if (result < 0) throw DdsError(what + ": " + dds_strretcode(result));
  return result;
}

dds_entity_t create_participant(int domain_id) {
  const dds_domainid_t domain =
      domain_id < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(domain_id);
  return check(dds_create_participant(domain, nullptr, nullptr),
               "DDS: cannot create a participant in domain " +
                   (domain_id < 0 ? std::string("(default)") : std::to_string(domain_id)) +
                   " (check CYCLONEDDS_URI)");
}

Entity create_topic(dds_entity_t participant, const dds_topic_descriptor_t* type,
                    const std::string& name) {
  return Entity(check(dds_create_topic(participant, type, name.c_str(), nullptr, nullptr),
                      "DDS: cannot create topic '" + name + "'"));
}

Qos& Qos::reliable(dds_duration_t max_blocking) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, max_blocking);
  return *this;
}

Qos& Qos::best_effort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}

Qos& Qos::keep_last(int depth) {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

Qos& Qos::transient_local(int depth) {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return *this;
}

Qos& Qos::lifespan(dds_duration_t duration) {
  dds_qset_lifespan(qos_, duration);
  return *this;
}

Qos& Qos::user_data(const std::string& text) {
  if (!text.empty()) dds_qset_userdata(qos_, text.data(), text.size());
  return *this;
}

bool wait_for_readers(dds_entity_t writer, std::uint32_t count, dds_duration_t timeout) {
  const dds_time_t deadline = dds_time() + timeout;
  dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS);
  Entity waitset(check(dds_create_waitset(dds_get_participant(writer)), "create a waitset"));
  check(dds_waitset_attach(waitset.get(), writer, writer), "attach a writer to a waitset");
  while (true) {
    dds_publication_matched_status_t status{};
    dds_get_publication_matched_status(writer, &status);
    if (status.current_count >= count) return true;
    const dds_time_t now = dds_time();
    if (now >= deadline) return false;
    dds_waitset_wait(waitset.get(), nullptr, 0, deadline - now);
  }
}

}  // namespace earshot::io::dds
