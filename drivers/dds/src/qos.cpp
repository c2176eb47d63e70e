#include "cellguard/link/qos.hpp"

#include "dds/dds.h"

namespace cellguard::link {

static_assert(kMaxBlockingNs == DDS_MSECS(1));

void QosDeleter::operator()(dds_qos* q) const noexcept { dds_delete_qos(q); }

QosPtr make_qos(Topic t, Role r, const LinkParams& p) {
  QosPtr q(dds_create_qos());
  dds_qos_t* qos = q.get();
  // Common to every topic: reliable (the final stop must arrive), volatile (a late joiner must
  // never act on an old command), plain CDR (SPEC §9), newest-first history.
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, kMaxBlockingNs);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_destination_order(qos, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);

  switch (t) {
    case Topic::kVelocityOverride:
    case Topic::kSafetyState:
      // The controller offers its tick-rate stream with a deadline and a MANUAL_BY_TOPIC lease:
      // every write asserts liveliness, so a loop that hangs (process alive, no writes) is
      // detected by both, a dead process also by the lease. Monitors of the safety state may
      // request less; the robot interface requests exactly the configured values.
      dds_qset_deadline(qos, p.override_deadline_ns);
      dds_qset_liveliness(qos, DDS_LIVELINESS_MANUAL_BY_TOPIC, p.override_lease_ns);
      if (r == Role::kReader) dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kOverrideReaderDepth);
      break;
    case Topic::kRobotState:
      dds_qset_deadline(qos, p.robot_state_deadline_ns);
      if (r == Role::kReader) dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kOverrideReaderDepth);
      break;
    case Topic::kObstacles:
    case Topic::kSkeletons:
    case Topic::kExternalSkeletons:
      // Every frame is a measurement for the tracker: keep a few.
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, r == Role::kWriter ? kFrameWriterDepth : kFrameReaderDepth);
      break;
    case Topic::kClockProbe:
    case Topic::kClockEcho:
      // A probe or echo that must be resent is worthless (its stamps measure the resend):
      // best effort, and a reader keeps a few in case several arrive in one wake-up.
      dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
      if (r == Role::kReader) dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kFrameReaderDepth);
      break;
    case Topic::kNodeHealth:
    case Topic::kDiagnostics:
    case Topic::kCount:
      break;
  }
  return q;
}

}  // namespace cellguard::link
