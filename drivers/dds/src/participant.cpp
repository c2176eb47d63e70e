#include "cellguard/link/participant.hpp"

#include <string>

#include "cellguard/link/qos.hpp"

namespace cellguard::link {

Entity& Entity::operator=(Entity&& o) noexcept {
  if (this != &o) {
    if (e_ > 0) dds_delete(e_);
    e_ = o.e_;
    o.e_ = 0;
  }
  return *this;
}

Entity::~Entity() {
  if (e_ > 0) dds_delete(e_);
}

dds_return_t check_dds(dds_return_t rc, const char* what) {
  if (rc < 0) {
    throw LinkError(std::string(what) + ": " + dds_strretcode(rc));
  }
  return rc;
}

Participant::Participant(const LinkParams& params) : params_(params) {
  if (const core::Status s = validate(params_); !s.ok()) {
    throw LinkError(std::string(s.field) + ": " + s.reason);
  }
  if (!params_.dds_config.empty()) {
    const dds_entity_t d = dds_create_domain(params_.domain_id, params_.dds_config.c_str());
    if (d == DDS_RETCODE_PRECONDITION_NOT_MET) {
      // Already created in this process (e.g. controller and robot interface in one test
      // process): that domain's configuration applies.
    } else {
      domain_ = Entity(check_dds(d, "dds_create_domain"));
    }
  }
  participant_ = Entity(check_dds(dds_create_participant(params_.domain_id, nullptr, nullptr),
                                  "dds_create_participant"));
  QosPtr q(dds_create_qos());
  if (!params_.partition.empty()) {
    dds_qset_partition1(q.get(), params_.partition.c_str());
  }
  publisher_ = Entity(check_dds(dds_create_publisher(participant_.get(), q.get(), nullptr), "dds_create_publisher"));
  subscriber_ = Entity(check_dds(dds_create_subscriber(participant_.get(), q.get(), nullptr), "dds_create_subscriber"));
}

Participant::~Participant() {
  // Children (topics, readers, writers) go with the participant; readers and writers owned by
  // other objects must be destroyed first (their Entity handles are then already gone).
  subscriber_ = Entity();
  publisher_ = Entity();
  participant_ = Entity();
  domain_ = Entity();
}

dds_entity_t Participant::topic(Topic t) {
  const auto i = static_cast<std::size_t>(t);
  if (topics_[i] > 0) return topics_[i];
  const std::string name = topic_name(t, params_.naming);
  topics_[i] = check_dds(dds_create_topic(participant_.get(), &topic_descriptor(t, params_.naming),
                                          name.c_str(), nullptr, nullptr),
                         "dds_create_topic");
  return topics_[i];
}

}  // namespace cellguard::link
