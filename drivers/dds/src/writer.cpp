#include "cellguard/link/writer.hpp"

#include "dds/dds.h"

namespace cellguard::link {

static_assert(sizeof(dds_instance_handle_t) == sizeof(std::uint64_t));

RegisteredWriter::RegisteredWriter(Participant& p, Topic t, const void* prototype) {
  const QosPtr q = make_qos(t, Role::kWriter, p.params());
  writer_ = Entity(check_dds(dds_create_writer(p.publisher(), p.topic(t), q.get(), nullptr), "dds_create_writer"));
  check_dds(dds_register_instance(writer_.get(), &instance_, prototype), "dds_register_instance");
}

RegisteredWriter::~RegisteredWriter() {
  if (writer_ && instance_ != 0) {
    dds_unregister_instance_ih(writer_.get(), instance_);
  }
}

ReturnCode RegisteredWriter::write(const void* sample) noexcept { return dds_write(writer_.get(), sample); }

ReturnCode RegisteredWriter::wait_for_acks(std::int64_t timeout_ns) noexcept {
  return dds_wait_for_acks(writer_.get(), timeout_ns);
}

std::uint32_t RegisteredWriter::matched_readers() const noexcept {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer_.get(), &st) < 0) return 0;
  return st.current_count;
}

}  // namespace cellguard::link
