#pragma once
// A process's attachment to the cell's DDS domain: domain (optionally with an XML config),
// participant, one publisher and one subscriber in the cell's partition, and the topics.
// Construction is start-up code: it throws LinkError on failure (never on a link thread).
// Entities are opaque handles here: Cyclone's API (dds/dds.h) is used inside drivers/dds only,
// everything else reads and writes through TypedReader (reader.hpp) and RegisteredWriter.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "cellguard/link/params.hpp"
#include "cellguard/link/topics.hpp"

namespace cellguard::link {

/// A DDS entity (Cyclone's dds_entity_t).
using EntityHandle = std::int32_t;
/// A DDS return code (Cyclone's dds_return_t; 0 = ok, < 0 = error).
using ReturnCode = std::int32_t;

/// Start-up failure of the link (entity creation, incompatible configuration).
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Owns one DDS entity handle; deletes it (and its children) on destruction. Move-only.
class Entity {
 public:
  Entity() noexcept = default;
  explicit Entity(EntityHandle e) noexcept : e_(e) {}
  Entity(Entity&& o) noexcept : e_(o.e_) { o.e_ = 0; }
  Entity& operator=(Entity&& o) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity();
  [[nodiscard]] EntityHandle get() const noexcept { return e_; }
  [[nodiscard]] explicit operator bool() const noexcept { return e_ > 0; }

 private:
  EntityHandle e_{0};
};

/// Throws LinkError("<what>: <dds error>") when rc < 0; returns rc otherwise.
ReturnCode check_dds(ReturnCode rc, const char* what);

/// The Cyclone DDS version the link was compiled against (its headers' DDS_VERSION).
[[nodiscard]] const char* cyclone_version() noexcept;

class Participant {
 public:
  /// Creates (or joins, when this process already configured it) the domain, then the
  /// participant, publisher and subscriber. Throws LinkError.
  explicit Participant(const LinkParams& params);
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  ~Participant();

  [[nodiscard]] EntityHandle participant() const noexcept { return participant_.get(); }
  [[nodiscard]] EntityHandle publisher() const noexcept { return publisher_.get(); }
  [[nodiscard]] EntityHandle subscriber() const noexcept { return subscriber_.get(); }
  [[nodiscard]] const LinkParams& params() const noexcept { return params_; }

  /// The topic entity, created on first use with its naming's type and name. Start-up only
  /// (not thread-safe). Throws LinkError.
  EntityHandle topic(Topic t);

 private:
  LinkParams params_;
  Entity domain_;  // only when this object created the domain with a config
  Entity participant_;
  Entity publisher_;
  Entity subscriber_;
  std::array<EntityHandle, kTopicCount> topics_{};  // children of the participant
};

}  // namespace cellguard::link
