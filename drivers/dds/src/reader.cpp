#include "cellguard/link/reader.hpp"

#include <cstdio>

#include "cellguard/link/qos.hpp"
#include "dds/dds.h"

namespace cellguard::link {

namespace {

std::uint32_t status_mask(std::uint32_t watch) noexcept {
  std::uint32_t m = DDS_DATA_AVAILABLE_STATUS;
  if ((watch & kWatchDeadline) != 0) m |= DDS_REQUESTED_DEADLINE_MISSED_STATUS;
  if ((watch & kWatchSampleLost) != 0) m |= DDS_SAMPLE_LOST_STATUS;
  if ((watch & kWatchLiveliness) != 0) m |= DDS_LIVELINESS_CHANGED_STATUS;
  if ((watch & kWatchIncompatibleQos) != 0) m |= DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS;
  if ((watch & kWatchWriters) != 0) m |= DDS_SUBSCRIPTION_MATCHED_STATUS;
  return m;
}

}  // namespace

ReaderBase::ReaderBase(Participant& p, Topic t, std::uint32_t watch) : watch_(watch) {
  const QosPtr q = make_qos(t, Role::kReader, p.params());
  reader_ = Entity(check_dds(dds_create_reader(p.subscriber(), p.topic(t), q.get(), nullptr), "dds_create_reader"));
  check_dds(dds_set_status_mask(reader_.get(), status_mask(watch)), "dds_set_status_mask");
  waitset_ = Entity(check_dds(dds_create_waitset(p.participant()), "dds_create_waitset"));
  guard_ = Entity(check_dds(dds_create_guardcondition(p.participant()), "dds_create_guardcondition"));
  check_dds(dds_waitset_attach(waitset_.get(), reader_.get(), 0), "dds_waitset_attach");
  check_dds(dds_waitset_attach(waitset_.get(), guard_.get(), 1), "dds_waitset_attach");
}

ReaderBase::~ReaderBase() {
  // Detach before the entities go (members are destroyed in reverse order of declaration).
  if (waitset_) {
    dds_waitset_detach(waitset_.get(), reader_.get());
    dds_waitset_detach(waitset_.get(), guard_.get());
  }
}

bool ReaderBase::wait(std::int64_t timeout_ns) noexcept {
  dds_attach_t triggered[2];
  return dds_waitset_wait(waitset_.get(), triggered, 2, timeout_ns) > 0;
}

void ReaderBase::interrupt() noexcept {
  if (guard_) dds_set_guardcondition(guard_.get(), true);
}

std::size_t ReaderBase::take_raw(void* buf, std::size_t stride, std::size_t n, bool* valid,
                                 WriterHandle* writer) noexcept {
  constexpr std::size_t kMax = 64;
  if (n > kMax) n = kMax;
  void* ptrs[kMax];
  dds_sample_info_t infos[kMax];
  auto* base = static_cast<unsigned char*>(buf);
  for (std::size_t i = 0; i < n; ++i) ptrs[i] = base + i * stride;
  const dds_return_t got = dds_take(reader_.get(), ptrs, infos, n, static_cast<std::uint32_t>(n));
  if (got <= 0) return 0;
  const auto count = static_cast<std::size_t>(got);
  for (std::size_t i = 0; i < count; ++i) {
    valid[i] = infos[i].valid_data;
    writer[i] = infos[i].publication_handle;
  }
  return count;
}

bool ReaderBase::writers_changed() noexcept {
  dds_subscription_matched_status_t ms{};
  return dds_get_subscription_matched_status(reader_.get(), &ms) == DDS_RETCODE_OK &&
         (ms.total_count_change != 0 || ms.current_count_change != 0);
}

int ReaderBase::matched_writers(WriterHandle* out, std::size_t n) const noexcept {
  static_assert(sizeof(WriterHandle) == sizeof(dds_instance_handle_t));
  const dds_return_t got = dds_get_matched_publications(reader_.get(), out, n);
  return got < 0 ? -1 : static_cast<int>(got);
}

void ReaderBase::writer_guid(WriterHandle h, char (&out)[40]) const noexcept {
  std::snprintf(out, sizeof out, "?");
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_.get(), h);
  if (ep == nullptr) return;
  for (std::size_t i = 0; i < 16; ++i) std::snprintf(out + 2 * i, 3, "%02x", ep->key.v[i]);
  dds_builtintopic_free_endpoint(ep);
}

ReaderEvents ReaderBase::take_events() noexcept {
  ReaderEvents ev;
  const dds_entity_t r = reader_.get();
  if ((watch_ & kWatchDeadline) != 0) {
    dds_requested_deadline_missed_status_t dl{};
    if (dds_get_requested_deadline_missed_status(r, &dl) == DDS_RETCODE_OK && dl.total_count_change > 0) {
      ev.deadline_missed = static_cast<std::uint32_t>(dl.total_count_change);
    }
  }
  if ((watch_ & kWatchSampleLost) != 0) {
    dds_sample_lost_status_t lost{};
    if (dds_get_sample_lost_status(r, &lost) == DDS_RETCODE_OK && lost.total_count_change > 0) {
      ev.samples_lost = static_cast<std::uint32_t>(lost.total_count_change);
    }
  }
  if ((watch_ & kWatchLiveliness) != 0) {
    dds_liveliness_changed_status_t lv{};
    ev.liveliness_lost = dds_get_liveliness_changed_status(r, &lv) == DDS_RETCODE_OK &&
                         lv.not_alive_count_change > 0 && lv.alive_count == 0;
  }
  if ((watch_ & kWatchIncompatibleQos) != 0) {
    dds_requested_incompatible_qos_status_t iq{};
    if (dds_get_requested_incompatible_qos_status(r, &iq) == DDS_RETCODE_OK && iq.total_count_change > 0) {
      ev.incompatible_qos = static_cast<std::uint32_t>(iq.total_count_change);
      ev.incompatible_policy = iq.last_policy_id;
    }
  }
  return ev;
}

}  // namespace cellguard::link
