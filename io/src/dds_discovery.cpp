#include "earshot/io/dds_discovery.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace earshot::io {

std::string user_data_text(const dds_qos_t* qos) {
  void* value = nullptr;
  std::size_t size = 0;
  if (qos == nullptr || !dds_qget_userdata(qos, &value, &size) || value == nullptr) return {};
  std::string text(static_cast<const char*>(value), size);
  dds_free(value);
  return text;
}

std::string guid_text(const dds_guid_t& guid) {
  std::string text;
  char hex[3];
  for (const unsigned char byte : guid.v) {
    std::snprintf(hex, sizeof hex, "%02x", byte);
    text += hex;
  }
  return text;
}

PublicationWatch::PublicationWatch(dds_entity_t participant, std::string topic_name)
    : topic_(std::move(topic_name)) {
  dds::check(dds_get_guid(participant, &own_), "DDS: cannot read the participant's GUID");
  reader_ = dds::Entity(dds::check(
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
      "DDS: cannot read the built-in publication topic"));
}

std::vector<std::string> PublicationWatch::others() {
  dds::take_each(reader_.get(), [&](const void* sample, const dds_sample_info_t& info) {
    const auto& endpoint = *static_cast<const dds_builtintopic_endpoint_t*>(sample);
    const std::string writer = guid_text(endpoint.key);  // set in invalid samples too
    if (info.instance_state != DDS_IST_ALIVE) {
      others_.erase(writer);  // the writer or its participant has gone
      return;
    }
    if (!info.valid_data || endpoint.topic_name == nullptr || endpoint.topic_name != topic_ ||
        std::memcmp(endpoint.participant_key.v, own_.v, sizeof own_.v) == 0) {
      return;
    }
    const std::string user = user_data_text(endpoint.qos);
    others_[writer] =
        user.empty() ? "a writer of participant " + guid_text(endpoint.participant_key) : user;
  });
  std::vector<std::string> out;
  for (const auto& [writer, description] : others_) out.push_back(description);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace earshot::io
