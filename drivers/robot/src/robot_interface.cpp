#include "cellguard/robot/robot_interface.hpp"

#include <cinttypes>
#include <ctime>

#include "cellguard/link/mapping.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/robot/log_robot.hpp"
#include "cellguard/robot/sim_robot.hpp"

namespace cellguard::robot {

namespace {

std::int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

const char* command_name(core::OverrideCommand c) noexcept {
  switch (c) {
    case core::OverrideCommand::kStop: return "stop";
    case core::OverrideCommand::kFollowPath: return "follow_path";
    case core::OverrideCommand::kVelocity: return "velocity";
  }
  return "unknown";
}

// Receiver wake-up without traffic, so stop() is honoured promptly.
constexpr dds_duration_t kRxIdleNs = DDS_MSECS(50);
constexpr std::size_t kLineBytes = 512;

}  // namespace

RobotInterface::RobotInterface(link::Participant& participant, const RobotInterfaceParams& params, std::FILE* out)
    : participant_(participant),
      params_(params),
      out_(out),
      monitor_(MonitorParams{participant.params().override_deadline_ns, params.resume_holdoff_ns,
                             link::OverrideLimits{params.max_tcp_speed_mps}}) {
  if (const core::Status s = validate(params_); !s.ok()) {
    throw link::LinkError(std::string(s.field) + ": " + s.reason);
  }
  if (params_.adapter == AdapterKind::kSim) {
    adapter_ = std::make_unique<SimRobot>(params_.sim);
  } else {
    adapter_ = std::make_unique<LogOnlyRobot>(params_.log, [this](const AppliedCommand& c, std::int64_t t) {
      char line[kLineBytes];
      std::snprintf(line, sizeof line,
                    "{\"event\": \"command\", \"t_ns\": %" PRId64 ", \"command\": \"%s\", \"protective_stop\": %s, "
                    "\"speed_scale\": %.6g, \"tcp_vel_mps\": [%.6g, %.6g, %.6g], \"seq\": %" PRIu64 "}",
                    t, command_name(c.command), c.protective_stop ? "true" : "false", c.speed_scale,
                    c.tcp_vel_mps.x, c.tcp_vel_mps.y, c.tcp_vel_mps.z, c.seq);
      emit(line);
    });
  }
  if (!params_.trajectory_file.empty()) {
    trajectory_ = std::fopen(params_.trajectory_file.c_str(), "w");
    if (trajectory_ == nullptr) {
      throw link::LinkError("cannot open robot_interface.trajectory_file " + params_.trajectory_file);
    }
    std::fputs("t_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,planned_vx_mps,planned_vy_mps,planned_vz_mps,"
               "command,protective_stop,speed_scale,override_seq,source_stamp_ns,rx_ns\n",
               trajectory_);
  }

  const link::QosPtr q = link::make_qos(link::Topic::kVelocityOverride, link::Role::kReader, participant.params());
  reader_ = link::Entity(link::check_dds(
      dds_create_reader(participant.subscriber(), participant.topic(link::Topic::kVelocityOverride), q.get(), nullptr),
      "dds_create_reader"));
  link::check_dds(dds_set_status_mask(reader_.get(), DDS_DATA_AVAILABLE_STATUS | DDS_REQUESTED_DEADLINE_MISSED_STATUS |
                                                         DDS_LIVELINESS_CHANGED_STATUS |
                                                         DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS),
                  "dds_set_status_mask");
  waitset_ = link::Entity(link::check_dds(dds_create_waitset(participant.participant()), "dds_create_waitset"));
  stop_cond_ = link::Entity(link::check_dds(dds_create_guardcondition(participant.participant()), "guardcondition"));
  link::check_dds(dds_waitset_attach(waitset_.get(), reader_.get(), 0), "dds_waitset_attach");
  link::check_dds(dds_waitset_attach(waitset_.get(), stop_cond_.get(), 1), "dds_waitset_attach");
  link::wire::RobotState proto{};
  state_writer_ = link::RegisteredWriter(participant, link::Topic::kRobotState, &proto);
}

RobotInterface::~RobotInterface() {
  stop();
  if (waitset_) {
    dds_waitset_detach(waitset_.get(), reader_.get());
    dds_waitset_detach(waitset_.get(), stop_cond_.get());
  }
  if (trajectory_ != nullptr) std::fclose(trajectory_);
}

void RobotInterface::emit(const char* line) noexcept {
  if (out_ == nullptr) return;
  const std::lock_guard<std::mutex> lock(out_mu_);
  std::fputs(line, out_);
  std::fputc('\n', out_);
  std::fflush(out_);
}

void RobotInterface::start() {
  char line[kLineBytes];
  std::snprintf(line, sizeof line,
                "{\"event\": \"start\", \"t_ns\": %" PRId64 ", \"adapter\": \"%s\", \"deadline_ns\": %" PRId64
                ", \"lease_ns\": %" PRId64 ", \"resume_holdoff_ns\": %" PRId64 ", \"period_ns\": %" PRId64 "}",
                now_ns(), adapter_->name(), participant_.params().override_deadline_ns,
                participant_.params().override_lease_ns, params_.resume_holdoff_ns, params_.period_ns);
  emit(line);
  stop_.store(false, std::memory_order_release);
  rx_thread_ = std::thread([this] { receive_loop(); });
  ctl_thread_ = std::thread([this] { control_loop(); });
}

void RobotInterface::stop() {
  if (!rx_thread_.joinable() && !ctl_thread_.joinable()) return;
  monitor_.on_fault(StopReason::kShutdown, now_ns());
  stop_.store(true, std::memory_order_release);
  dds_set_guardcondition(stop_cond_.get(), true);
  if (rx_thread_.joinable()) rx_thread_.join();
  if (ctl_thread_.joinable()) ctl_thread_.join();
  drain_events(now_ns());
}

core::RobotState RobotInterface::last_state() const noexcept {
  const std::lock_guard<std::mutex> lock(state_mu_);
  return last_state_;
}

void RobotInterface::receive_loop() noexcept {
  link::wire::VelocityOverride samples[link::kOverrideReaderDepth];
  void* ptrs[link::kOverrideReaderDepth];
  dds_sample_info_t infos[link::kOverrideReaderDepth];
  dds_attach_t triggered[2];
  while (!stop_.load(std::memory_order_acquire)) {
    (void)dds_waitset_wait(waitset_.get(), triggered, 2, kRxIdleNs);
    if (stop_.load(std::memory_order_acquire)) break;
    for (std::size_t i = 0; i < link::kOverrideReaderDepth; ++i) ptrs[i] = &samples[i];
    const dds_return_t n = dds_take(reader_.get(), ptrs, infos, link::kOverrideReaderDepth, link::kOverrideReaderDepth);
    const std::int64_t rx = now_ns();
    for (dds_return_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (infos[k].valid_data) monitor_.on_sample(samples[k], rx);
    }
    dds_requested_deadline_missed_status_t dl{};
    if (dds_get_requested_deadline_missed_status(reader_.get(), &dl) == DDS_RETCODE_OK && dl.total_count_change > 0) {
      counters_.deadline_missed.fetch_add(1, std::memory_order_relaxed);
      monitor_.on_fault(StopReason::kDeadlineMissed, rx);
    }
    dds_liveliness_changed_status_t lv{};
    if (dds_get_liveliness_changed_status(reader_.get(), &lv) == DDS_RETCODE_OK && lv.not_alive_count_change > 0 &&
        lv.alive_count == 0) {
      counters_.liveliness_lost.fetch_add(1, std::memory_order_relaxed);
      monitor_.on_fault(StopReason::kLivelinessLost, rx);
    }
    dds_requested_incompatible_qos_status_t iq{};
    if (dds_get_requested_incompatible_qos_status(reader_.get(), &iq) == DDS_RETCODE_OK && iq.total_count_change > 0) {
      counters_.incompatible_qos.fetch_add(1, std::memory_order_relaxed);
      char line[kLineBytes];
      std::snprintf(line, sizeof line,
                    "{\"event\": \"incompatible_qos\", \"t_ns\": %" PRId64 ", \"policy_id\": %u}", rx,
                    static_cast<unsigned>(iq.last_policy_id));
      emit(line);
    }
  }
}

void RobotInterface::control_loop() noexcept {
  std::int64_t next = now_ns();
  link::wire::RobotState w{};
  while (!stop_.load(std::memory_order_acquire)) {
    const std::int64_t t = now_ns();
    if (t - next > params_.period_ns) {
      counters_.late_steps.fetch_add(1, std::memory_order_relaxed);
      next = t;  // do not try to catch up on missed periods
    }
    const AppliedCommand cmd = monitor_.tick(t);
    const core::RobotState s = adapter_->step(cmd, t);
    link::to_wire(s, w);
    if (state_writer_.write(&w) < 0) {
      counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
    } else {
      counters_.states_published.fetch_add(1, std::memory_order_relaxed);
    }
    counters_.steps.fetch_add(1, std::memory_order_relaxed);
    if (trajectory_ != nullptr) {
      std::fprintf(trajectory_,
                   "%" PRId64 ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s,%d,%.9g,%" PRIu64 ",%" PRId64
                   ",%" PRId64 "\n",
                   t, s.tcp_pos_m.x, s.tcp_pos_m.y, s.tcp_pos_m.z, s.tcp_vel_mps.x, s.tcp_vel_mps.y, s.tcp_vel_mps.z,
                   s.planned_vel_mps.x, s.planned_vel_mps.y, s.planned_vel_mps.z, command_name(cmd.command),
                   cmd.protective_stop ? 1 : 0, cmd.speed_scale, cmd.seq, cmd.source_stamp_ns, cmd.rx_ns);
    }
    {
      const std::lock_guard<std::mutex> lock(state_mu_);
      last_state_ = s;
      last_cmd_ = cmd;
    }
    next += params_.period_ns;
    sleep_until(next);
  }
  // Last period: brake under the shutdown stop for as long as the adapter needs is the robot
  // controller's job; the simulated robot just records the stop command once more.
  const AppliedCommand cmd = monitor_.tick(now_ns());
  (void)adapter_->step(cmd, now_ns());
  if (trajectory_ != nullptr) std::fflush(trajectory_);
}

void RobotInterface::drain_events(std::int64_t t_ns) {
  MonitorEvent e;
  char line[kLineBytes];
  while (monitor_.pop_event(e)) {
    if (e.kind == MonitorEvent::Kind::kProtectiveStop) {
      std::snprintf(line, sizeof line,
                    "{\"event\": \"protective_stop\", \"reason\": \"%s\", \"t_ns\": %" PRId64 ", \"seq\": %" PRIu64 "}",
                    to_string(e.reason), e.t_ns, e.seq);
    } else {
      std::snprintf(line, sizeof line, "{\"event\": \"resume\", \"t_ns\": %" PRId64 ", \"seq\": %" PRIu64 "}", e.t_ns,
                    e.seq);
    }
    emit(line);
  }
  if (params_.state_period_ns > 0 && t_ns >= next_state_line_ns_) {
    next_state_line_ns_ = t_ns + params_.state_period_ns;
    core::RobotState s;
    AppliedCommand c;
    {
      const std::lock_guard<std::mutex> lock(state_mu_);
      s = last_state_;
      c = last_cmd_;
    }
    if (s.stamp_ns == 0) return;  // no control period has run yet
    std::snprintf(line, sizeof line,
                  "{\"event\": \"state\", \"t_ns\": %" PRId64 ", \"tcp_pos_m\": [%.6f, %.6f, %.6f], "
                  "\"tcp_vel_mps\": [%.6f, %.6f, %.6f], \"command\": \"%s\", \"protective_stop\": %s, "
                  "\"override_seq\": %" PRIu64 ", \"source_stamp_ns\": %" PRId64 ", \"rx_ns\": %" PRId64 "}",
                  s.stamp_ns, s.tcp_pos_m.x, s.tcp_pos_m.y, s.tcp_pos_m.z, s.tcp_vel_mps.x, s.tcp_vel_mps.y,
                  s.tcp_vel_mps.z, command_name(c.command), c.protective_stop ? "true" : "false", c.seq,
                  c.source_stamp_ns, c.rx_ns);
    emit(line);
  }
}

}  // namespace cellguard::robot
