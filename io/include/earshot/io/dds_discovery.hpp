#pragma once
// Who else writes a topic, as DDS discovery knows it: Cyclone's built-in DCPSPublication
// topic, read by a reader of our own participant. Two earshotd on one domain and prefix
// would otherwise both publish, and a listener could not tell their streams apart.

#include <dds/dds.h>

#include <map>
#include <string>
#include <vector>

#include "earshot/io/dds.hpp"

namespace earshot::io {

// The user data of an endpoint's QoS as text ("" when it has none). earshotd puts its
// instance ("earshotd@host:pid") there, so that others can name it.
std::string user_data_text(const dds_qos_t* qos);
// A GUID as 32 hex digits.
std::string guid_text(const dds_guid_t& guid);

class PublicationWatch {
 public:
  // Watches the writers of `topic_name` that belong to participants other than
  // `participant`. Throws dds::DdsError.
  PublicationWatch(dds_entity_t participant, std::string topic_name);

  // The other writers now (discovery's news taken first): each by its user data, or
  // "a writer of participant <GUID>" when it carries none. Sorted.
  std::vector<std::string> others();

 private:
  dds::Entity reader_;
  dds_guid_t own_{};
  std::string topic_;
  std::map<std::string, std::string> others_;  // writer GUID -> description
};

}  // namespace earshot::io
