#include "cellguard/link/participant.hpp"

#include <ctime>
#include <string>

#include "cellguard/link/qos.hpp"
#include "cellguard/link/security.hpp"
#include "dds/dds.h"
#include "dds/version.h"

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

static_assert(sizeof(EntityHandle) == sizeof(dds_entity_t) && sizeof(ReturnCode) == sizeof(dds_return_t));

const char* cyclone_version() noexcept { return DDS_VERSION; }

ReturnCode check_dds(ReturnCode rc, const char* what) {
  if (rc < 0) {
    throw LinkError(std::string(what) + ": " + dds_strretcode(rc));
  }
  return rc;
}

namespace {

// The participant, with this process's DDS Security identity when the cell is secured: the
// credentials are checked first so a problem is named in words (Cyclone's own message is
// "validating local permissions failed" on its log).
dds_entity_t create_participant(const LinkParams& p) {
  if (!p.security.enabled) {
    return check_dds(dds_create_participant(p.domain_id, nullptr, nullptr), "dds_create_participant");
  }
  if (p.security.role.empty()) {
    throw LinkError("link.security: enabled, but this process chose no identity (role) to run as");
  }
  const auto problems = check_credentials(p.security, p.security.role, static_cast<std::int64_t>(std::time(nullptr)));
  if (!problems.empty()) {
    std::string why = "DDS Security credentials of '" + p.security.role + "' rejected:";
    for (const auto& e : problems) why += "\n  " + e.field + ": " + e.reason;
    why += "\n  (a cell without a PKI makes one with: " + make_pki_command(p.security) + ")";
    throw LinkError(why);
  }
  QosPtr q(dds_create_qos());
  set_security_qos(q.get(), resolve_files(p.security, p.security.role));
  const dds_entity_t e = dds_create_participant(p.domain_id, q.get(), nullptr);
  if (e < 0) {
    throw LinkError(std::string("dds_create_participant: DDS Security refused the identity '") + p.security.role +
                    "': " + dds_strretcode(e) + " (Cyclone's reason is on its log; plugins in '" +
                    security_plugin_dir() + "')");
  }
  return e;
}

}  // namespace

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
  participant_ = Entity(create_participant(params_));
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

EntityHandle Participant::topic(Topic t) {
  const auto i = static_cast<std::size_t>(t);
  if (topics_[i] > 0) return topics_[i];
  const std::string name = topic_name(t, params_.naming);
  topics_[i] = check_dds(dds_create_topic(participant_.get(), &topic_descriptor(t, params_.naming),
                                          name.c_str(), nullptr, nullptr),
                         "dds_create_topic");
  return topics_[i];
}

}  // namespace cellguard::link
