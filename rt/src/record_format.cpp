#include "cellguard/rt/record_format.hpp"

#include "record_v1.hpp"
#include "record_v2.hpp"

#include <array>
#include <cstddef>
#include <cstring>

namespace cellguard::rt::record {

namespace {

// A record = prefix (up to its fixed array) | the array's first n elements | suffix (after it).
template <class T, class E>
struct CompactLayout {
  std::size_t array_offset;
  std::size_t capacity;
  [[nodiscard]] std::size_t suffix_offset() const noexcept { return array_offset + capacity * sizeof(E); }
  [[nodiscard]] std::size_t suffix_bytes() const noexcept { return sizeof(T) - suffix_offset(); }
};

template <class T, class E>
std::uint32_t encode_compact(const T& rec, const CompactLayout<T, E>& l, std::uint32_t count, std::byte* out) noexcept {
  const auto* src = reinterpret_cast<const std::byte*>(&rec);
  const std::size_t n = count < l.capacity ? count : l.capacity;
  std::memcpy(out, src, l.array_offset);
  std::memcpy(out + l.array_offset, src + l.array_offset, n * sizeof(E));
  std::memcpy(out + l.array_offset + n * sizeof(E), src + l.suffix_offset(), l.suffix_bytes());
  return static_cast<std::uint32_t>(l.array_offset + n * sizeof(E) + l.suffix_bytes());
}

// count_of reads the element count from the already-copied prefix of out.
template <class T, class E, class CountOf>
bool decode_compact(const std::byte* in, std::uint32_t size, const CompactLayout<T, E>& l, T& out,
                    CountOf count_of) noexcept {
  const std::size_t fixed = l.array_offset + l.suffix_bytes();
  if (size < fixed || (size - fixed) % sizeof(E) != 0) {
    return false;
  }
  const std::size_t n = (size - fixed) / sizeof(E);
  if (n > l.capacity) {
    return false;
  }
  out = T{};
  auto* dst = reinterpret_cast<std::byte*>(&out);
  std::memcpy(dst, in, l.array_offset);
  const std::uint32_t count = count_of(out);
  const std::size_t expect = count < l.capacity ? count : l.capacity;
  if (expect != n) {
    return false;
  }
  std::memcpy(dst + l.array_offset, in + l.array_offset, n * sizeof(E));
  std::memcpy(dst + l.suffix_offset(), in + l.array_offset + n * sizeof(E), l.suffix_bytes());
  return true;
}

constexpr CompactLayout<core::ObstacleFrame, core::Obstacle> kObstacleLayout{offsetof(core::ObstacleFrame, obstacles),
                                                                           core::kMaxObstacles};
constexpr CompactLayout<core::SkeletonFrame, core::Person> kSkeletonLayout{offsetof(core::SkeletonFrame, persons),
                                                                         core::kMaxPersons};
constexpr CompactLayout<core::RobotState, core::Capsule> kRobotLayout{offsetof(core::RobotState, capsules),
                                                                    core::kMaxCapsules};
constexpr CompactLayout<v1::RobotState, v1::Capsule> kRobotLayoutV1{offsetof(v1::RobotState, capsules),
                                                                   core::kMaxCapsules};

// Version 1's records that version 2 reads with today's types must not have changed.
static_assert(sizeof(core::ObstacleFrame) == v1::kObstacleFrameBytes, "ObstacleFrame changed: freeze v1's in record_v1.hpp");
static_assert(sizeof(core::SkeletonFrame) == v1::kSkeletonFrameBytes, "SkeletonFrame changed: freeze v1's in record_v1.hpp");
static_assert(sizeof(core::InputHealth) == v1::kInputHealthBytes, "InputHealth changed: freeze v1's in record_v1.hpp");
static_assert(sizeof(core::TickOutputs) == v1::kTickOutputsBytes, "TickOutputs changed: freeze v1's in record_v1.hpp");
static_assert(sizeof(v1::RobotState) == v1::kRobotStateBytes);
static_assert(sizeof(v1::SupervisorParams) == v1::kSupervisorParamsBytes);
static_assert(sizeof(v1::Header) == v1::kHeaderBytes);
static_assert(v1::kHeaderBytes <= kMaxHeaderBytes);
static_assert(sizeof(v2::Header) <= kMaxHeaderBytes);

core::SupervisorParams from_v1(const v1::SupervisorParams& o) noexcept {
  core::SupervisorParams p;
  p.period_ns = o.period_ns;
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    p.streams[i] = {o.streams[i].max_age_ns, o.streams[i].required};
  }
  p.future_tolerance_ns = o.future_tolerance_ns;
  p.recovery_holdoff_ns = o.recovery_holdoff_ns;
  core::TrackerParams& t = p.tracker;
  t.sigma0_m = o.tracker.sigma0_m;
  t.init_interval_s = o.tracker.init_interval_s;
  t.noise_model = o.tracker.noise_model == 0 ? core::ProcessNoiseModel::kConstant
                                             : core::ProcessNoiseModel::kWhiteAcceleration;
  t.q_pos_m2 = o.tracker.q_pos_m2;
  t.q_vel_m2ps2 = o.tracker.q_vel_m2ps2;
  t.sigma_accel_mps2 = o.tracker.sigma_accel_mps2;
  t.meas_sigma_m = o.tracker.meas_sigma_m;
  t.gate_chi2 = o.tracker.gate_chi2;
  t.reinit_after_rejects = o.tracker.reinit_after_rejects;
  t.joint_timeout_ns = o.tracker.joint_timeout_ns;
  t.track_timeout_ns = o.tracker.track_timeout_ns;
  t.max_update_dt_s = o.tracker.max_update_dt_s;
  t.association_gate_m = o.tracker.association_gate_m;
  t.min_confidence = o.tracker.min_confidence;
  t.max_prediction_ns = o.tracker.max_prediction_ns;
  p.danger = {o.danger.rho_m, o.danger.f_head_mps, o.danger.f_arm_mps, o.danger.classify_margin_m,
              o.danger.di_exit_ratio};
  core::StrategyParams& st = p.strategy;
  st.escape_distance_m = o.strategy.escape_distance_m;
  st.escape_speed_ratio = o.strategy.escape_speed_ratio;
  st.escape_min_speed_mps = o.strategy.escape_min_speed_mps;
  st.escape_hysteresis_m = o.strategy.escape_hysteresis_m;
  st.head_k_shape = o.strategy.head_k_shape;
  // Version 1's "0 = 2 / rho" (the unit-mixing reading of eq. 30), within today's range.
  const double v0 = o.strategy.head_v0_mps > 0.0 ? o.strategy.head_v0_mps : 2.0 / o.danger.rho_m;
  st.head_v0_mps = v0 < 0.01 ? 0.01 : (v0 > 10.0 ? 10.0 : v0);
  st.head_retreat_min_ns = o.strategy.head_retreat_min_ns;
  st.arm_deflect_min_ns = o.strategy.arm_deflect_min_ns;
  st.hold_off_ns = o.strategy.hold_off_ns;
  st.movement_area_margin_m = o.strategy.movement_area_margin_m;
  st.arm_c = o.strategy.arm_c;
  st.replan_margin_m = o.strategy.replan_margin_m;
  st.replan_reach_m = o.strategy.replan_reach_m;
  st.replan_timeout_ns = o.strategy.replan_timeout_ns;
  p.limits = {o.limits.max_tcp_speed_mps, o.limits.max_position_m, o.limits.max_input_speed_mps};
  // Version 1's SSM: the measured closing speed of the nearest joint with a floor, T_s fixed.
  core::SsmParams& m = p.ssm;
  m.human_speed = core::HumanSpeedModel::kMeasured;
  m.k_sigma = 0.0;
  m.new_track_ns = 0;
  m.v_h_min_mps = o.ssm.v_h_min_mps;
  m.t_r_s = o.ssm.t_r_s;
  m.a_stop_mps2 = o.ssm.a_stop_mps2;
  const double t_full = o.ssm.a_stop_mps2 > 0.0 ? o.limits.max_tcp_speed_mps / o.ssm.a_stop_mps2 : o.ssm.t_s_s;
  m.t_s_s = o.ssm.t_s_s > t_full ? o.ssm.t_s_s : t_full;
  m.c_m = o.ssm.c_m;
  m.z_d_m = o.ssm.z_d_m;
  m.z_r_m = o.ssm.z_r_m;
  m.radius_head_m = 0.0;
  m.radius_arm_m = 0.0;
  m.radius_body_m = 0.0;
  return p;
}

}  // namespace

const char* to_string(EntryKind k) noexcept {
  switch (k) {
    case EntryKind::kCamera:
      return "camera";
    case EntryKind::kKinect:
      return "kinect";
    case EntryKind::kExternal:
      return "external_skeleton";
    case EntryKind::kRobot:
      return "robot";
    case EntryKind::kTick:
      return "tick";
    case EntryKind::kGap:
      return "gap";
    case EntryKind::kEnd:
      return "end";
  }
  return "unknown";
}

std::uint32_t encode(const core::ObstacleFrame& rec, std::byte* out) noexcept {
  return encode_compact(rec, kObstacleLayout, rec.count, out);
}
std::uint32_t encode(const core::SkeletonFrame& rec, std::byte* out) noexcept {
  return encode_compact(rec, kSkeletonLayout, rec.count, out);
}
std::uint32_t encode(const core::RobotState& rec, std::byte* out) noexcept {
  return encode_compact(rec, kRobotLayout, rec.capsule_count, out);
}

bool decode(const std::byte* in, std::uint32_t size, core::ObstacleFrame& out) noexcept {
  return decode_compact(in, size, kObstacleLayout, out, [](const core::ObstacleFrame& f) { return f.count; });
}
bool decode(const std::byte* in, std::uint32_t size, core::SkeletonFrame& out) noexcept {
  return decode_compact(in, size, kSkeletonLayout, out, [](const core::SkeletonFrame& f) { return f.count; });
}
bool decode(const std::byte* in, std::uint32_t size, core::RobotState& out) noexcept {
  return decode_compact(in, size, kRobotLayout, out, [](const core::RobotState& r) { return r.capsule_count; });
}

const char* parse_header(const std::byte* raw, Header& out) noexcept {
  // The integer fields in front of params, read without touching params.
  std::array<std::uint32_t, 8> words{};
  std::memcpy(words.data(), raw, sizeof words);
  static_assert(offsetof(Header, period_ns) == sizeof(words));
  if (words[0] != kEndianMark) {
    return "recorded on a machine of the other byte order";
  }
  if (words[1] != sizeof(core::ObstacleFrame) || words[2] != sizeof(core::SkeletonFrame) ||
      words[3] != sizeof(core::RobotState) || words[4] != sizeof(core::InputHealth) ||
      words[5] != sizeof(core::TickOutputs) || words[6] != sizeof(core::SupervisorParams)) {
    return "record layout differs from this build (recorded by another cellguard version or ABI)";
  }
  // bool members must hold 0 or 1 before the bytes may be read as a bool-bearing struct.
  const std::size_t base = offsetof(Header, params) + offsetof(core::SupervisorParams, streams);
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    const auto b =
        static_cast<unsigned char>(raw[base + i * sizeof(core::StreamParams) + offsetof(core::StreamParams, required)]);
    if (b > 1U) {
      return "supervisor parameters hold an invalid boolean";
    }
  }
  std::memcpy(static_cast<void*>(&out), raw, sizeof(Header));
  if (!core::validate(out.params).ok()) {
    return "supervisor parameters in the header do not validate";
  }
  if (out.period_ns != out.params.period_ns) {
    return "loop period in the header differs from the supervisor's";
  }
  return nullptr;
}

namespace {
// Version 2 (main @33850b1): the records and outputs as today, the header's parameters without
// version 3's keys.
const char* parse_header_v2(const std::byte* raw, Header& out) noexcept {
  std::array<std::uint32_t, 8> words{};
  std::memcpy(words.data(), raw, sizeof words);
  if (words[0] != kEndianMark) {
    return "recorded on a machine of the other byte order";
  }
  if (words[1] != sizeof(core::ObstacleFrame) || words[2] != sizeof(core::SkeletonFrame) ||
      words[3] != sizeof(core::RobotState) || words[4] != sizeof(core::InputHealth) ||
      words[5] != sizeof(core::TickOutputs) || words[6] != sizeof(v2::SupervisorParams)) {
    return "record layout differs from version 2 as cellguard 33850b1 wrote it";
  }
  const std::size_t base = offsetof(v2::Header, params) + offsetof(v2::SupervisorParams, streams);
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    const auto b =
        static_cast<unsigned char>(raw[base + i * sizeof(core::StreamParams) + offsetof(core::StreamParams, required)]);
    if (b > 1U) {
      return "supervisor parameters hold an invalid boolean";
    }
  }
  const auto model = static_cast<unsigned char>(
      raw[offsetof(v2::Header, params) + offsetof(v2::SupervisorParams, tracker) + offsetof(v2::TrackerParams, noise_model)]);
  const auto speed = static_cast<unsigned char>(
      raw[offsetof(v2::Header, params) + offsetof(v2::SupervisorParams, ssm) + offsetof(core::SsmParams, human_speed)]);
  if (model > 1U || speed > 1U) {
    return "supervisor parameters hold an invalid model code";
  }
  v2::Header h{};
  std::memcpy(static_cast<void*>(&h), raw, sizeof h);
  out = Header{};
  out.period_ns = h.period_ns;
  out.start_monotonic_ns = h.start_monotonic_ns;
  out.start_realtime_ns = h.start_realtime_ns;
  out.params = v2::from_v2(h.params);
  if (!core::validate(out.params).ok()) {
    return "version-2 supervisor parameters do not map onto this build's (they do not validate)";
  }
  if (out.period_ns != out.params.period_ns) {
    return "loop period in the header differs from the supervisor's";
  }
  return nullptr;
}
}  // namespace

std::size_t header_size_of(std::uint32_t version) noexcept {
  switch (version) {
    case 1:
      return v1::kHeaderBytes;
    case 2:
      return sizeof(v2::Header);
    case kVersion:
      return sizeof(Header);
    default:
      return 0;
  }
}

const char* parse_header(std::uint32_t version, const std::byte* raw, Header& out) noexcept {
  if (version == kVersion) {
    return parse_header(raw, out);
  }
  if (version == 2) {
    return parse_header_v2(raw, out);
  }
  if (version != 1) {
    return "record log version this build cannot read";
  }
  std::array<std::uint32_t, 8> words{};
  std::memcpy(words.data(), raw, sizeof words);
  if (words[0] != kEndianMark) {
    return "recorded on a machine of the other byte order";
  }
  if (words[1] != v1::kObstacleFrameBytes || words[2] != v1::kSkeletonFrameBytes || words[3] != v1::kRobotStateBytes ||
      words[4] != v1::kInputHealthBytes || words[5] != v1::kTickOutputsBytes ||
      words[6] != v1::kSupervisorParamsBytes) {
    return "record layout differs from version 1 as cellguard 3c607be wrote it";
  }
  const std::size_t base = offsetof(v1::Header, params);
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    const auto b = static_cast<unsigned char>(raw[base + offsetof(v1::SupervisorParams, streams) +
                                                  i * sizeof(v1::StreamParams) + offsetof(v1::StreamParams, required)]);
    if (b > 1U) {
      return "supervisor parameters hold an invalid boolean";
    }
  }
  v1::Header h{};
  std::memcpy(static_cast<void*>(&h), raw, sizeof h);
  if (h.params.tracker.noise_model > 1U) {
    return "supervisor parameters hold an invalid noise model";
  }
  out = Header{};
  out.period_ns = h.period_ns;
  out.start_monotonic_ns = h.start_monotonic_ns;
  out.start_realtime_ns = h.start_realtime_ns;
  out.params = from_v1(h.params);
  if (!core::validate(out.params).ok()) {
    return "version-1 supervisor parameters do not map onto this build's (they do not validate)";
  }
  if (out.period_ns != out.params.period_ns) {
    return "loop period in the header differs from the supervisor's";
  }
  return nullptr;
}

bool decode(std::uint32_t version, const std::byte* in, std::uint32_t size, core::RobotState& out) noexcept {
  if (version == kVersion || version == 2) {  // RobotState is unchanged since version 2
    return decode(in, size, out);
  }
  if (version != 1) {
    return false;
  }
  v1::RobotState o{};
  if (!decode_compact(in, size, kRobotLayoutV1, o, [](const v1::RobotState& r) { return r.capsule_count; })) {
    return false;
  }
  out = core::RobotState{};
  out.stamp_ns = o.stamp_ns;
  out.seq = o.seq;
  out.tcp_pos_m = o.tcp_pos_m;
  out.tcp_vel_mps = o.tcp_vel_mps;
  out.planned_vel_mps = o.planned_vel_mps;
  out.path_start_m = o.path_start_m;
  out.path_target_m = o.path_target_m;
  out.flags = o.flags;
  out.capsule_count = o.capsule_count;
  for (std::size_t i = 0; i < core::kMaxCapsules; ++i) {
    out.capsules[i].a_m = o.capsules[i].a_m;
    out.capsules[i].b_m = o.capsules[i].b_m;
    out.capsules[i].radius_m = o.capsules[i].radius_m;
  }
  out.applied_override_seq = o.applied_override_seq;
  return true;
}

void fill_slot(RecordSlot& slot, EntryKind kind, const core::ObstacleFrame& rec) noexcept {
  slot.kind = kind;
  slot.flags = 0;
  slot.size = encode(rec, slot.payload.data());
}
void fill_slot(RecordSlot& slot, EntryKind kind, const core::SkeletonFrame& rec) noexcept {
  slot.kind = kind;
  slot.flags = 0;
  slot.size = encode(rec, slot.payload.data());
}
void fill_slot(RecordSlot& slot, EntryKind kind, const core::RobotState& rec) noexcept {
  slot.kind = kind;
  slot.flags = 0;
  slot.size = encode(rec, slot.payload.data());
}
void fill_slot(RecordSlot& slot, const TickEntry& e) noexcept {
  slot.kind = EntryKind::kTick;
  slot.flags = 0;
  slot.size = encode_plain(e, slot.payload.data());
}
void fill_slot(RecordSlot& slot, const GapEntry& e) noexcept {
  slot.kind = EntryKind::kGap;
  slot.flags = 0;
  slot.size = encode_plain(e, slot.payload.data());
}
void fill_slot(RecordSlot& slot, const EndEntry& e) noexcept {
  slot.kind = EntryKind::kEnd;
  slot.flags = 0;
  slot.size = encode_plain(e, slot.payload.data());
}

}  // namespace cellguard::rt::record
