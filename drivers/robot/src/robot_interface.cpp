#include "cellguard/robot/robot_interface.hpp"

#include <algorithm>
#include <cinttypes>
#include <ctime>

#include "cellguard/core/names.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/security_params.hpp"
#include "cellguard/robot/log_robot.hpp"
#include "cellguard/robot/sim_robot.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::robot {

namespace {

const char* command_name(core::OverrideCommand c) noexcept { return core::enum_name(core::kOverrideCommandNames, c); }

// Receiver wake-up without traffic, so stop() is honoured promptly.
constexpr std::int64_t kRxIdleNs = 50'000'000;
constexpr std::size_t kLineBytes = 512;

link::ClockSyncOptions clock_options(const link::LinkParams& lp) {
  link::ClockSyncOptions o;
  o.own_streams = link::kStreamBitRobotState;
  o.probe = !lp.shared_clock;
  return o;
}

}  // namespace

RobotInterface::RobotInterface(link::Participant& participant, const RobotInterfaceParams& params, std::FILE* out)
    : participant_(participant),
      params_(params),
      out_(out),
      monitor_(MonitorParams{participant.params().override_deadline_ns, params.resume_holdoff_ns,
                             link::OverrideLimits{params.max_tcp_speed_mps}}),
      clock_(participant, clock_options(participant.params())) {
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
    // The header is written with the first row: its capsule columns (convention 3) follow the
    // robot's links, which the adapter reports with its first state.
  }

  reader_ = std::make_unique<OverrideReader>(participant, link::Topic::kVelocityOverride,
                                             link::kWatchDeadline | link::kWatchLiveliness |
                                                 link::kWatchIncompatibleQos | link::kWatchWriters);
  link::wire::RobotState proto{};
  state_writer_ = link::RegisteredWriter(participant, link::Topic::kRobotState, &proto);
}

RobotInterface::~RobotInterface() {
  stop();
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
                ", \"lease_ns\": %" PRId64 ", \"resume_holdoff_ns\": %" PRId64 ", \"period_ns\": %" PRId64
                ", \"security\": \"%s\"}",
                rt::monotonic_now_ns(), adapter_->name(), participant_.params().override_deadline_ns,
                participant_.params().override_lease_ns, params_.resume_holdoff_ns, params_.period_ns,
                participant_.params().security.enabled ? link::to_string(participant_.params().security.crypto)
                                                       : "UNSECURED");
  emit(line);
  clock_.start();
  stop_.store(false, std::memory_order_release);
  rx_thread_ = std::thread([this] { receive_loop(); });
  ctl_thread_ = std::thread([this] { control_loop(); });
}

void RobotInterface::stop() {
  if (!rx_thread_.joinable() && !ctl_thread_.joinable()) return;
  monitor_.on_fault(StopReason::kShutdown, rt::monotonic_now_ns());
  stop_.store(true, std::memory_order_release);
  reader_->interrupt();
  if (rx_thread_.joinable()) rx_thread_.join();
  if (ctl_thread_.joinable()) ctl_thread_.join();
  clock_.stop();
  drain_events(rt::monotonic_now_ns());
}

link::ClockEstimate RobotInterface::controller_clock() const noexcept {
  return clock_.estimate(link::kStreamBitOverride);
}

core::RobotState RobotInterface::last_state() const noexcept {
  const std::lock_guard<std::mutex> lock(state_mu_);
  return last_state_;
}

void RobotInterface::refresh_writers(std::int64_t now) noexcept {
  link::WriterHandle handles[kMaxTrackedWriters];
  const int n = reader_->matched_writers(handles, kMaxTrackedWriters);
  if (n < 0) return;
  const WriterPin::Change c = pin_.update(handles, static_cast<std::size_t>(n));
  char line[kLineBytes];
  char guid[40];
  char other[40];
  if (c.released) {
    std::snprintf(line, sizeof line, "{\"event\": \"writer_released\", \"t_ns\": %" PRId64 ", \"writers\": %zu}", now,
                  c.writers);
    emit(line);
  }
  if (c.pinned) {
    reader_->writer_guid(c.pinned_writer, guid);
    std::snprintf(line, sizeof line, "{\"event\": \"writer_pinned\", \"t_ns\": %" PRId64 ", \"writer\": \"%s\"}", now,
                  guid);
    emit(line);
  }
  if (c.conflict_began) {
    counters_.writer_conflicts.fetch_add(1, std::memory_order_relaxed);
    monitor_.on_writer_conflict(true, now);
    reader_->writer_guid(pin_.pinned(), guid);
    reader_->writer_guid(c.other_writer, other);
    std::snprintf(line, sizeof line,
                  "{\"event\": \"second_writer\", \"t_ns\": %" PRId64
                  ", \"writers\": %zu, \"pinned\": \"%s\", \"other\": \"%s\"}",
                  now, c.writers, pin_.pinned() != 0 ? guid : "none", other);
    emit(line);
  }
  if (c.conflict_ended) {
    monitor_.on_writer_conflict(false, now);
    std::snprintf(line, sizeof line, "{\"event\": \"writer_conflict_over\", \"t_ns\": %" PRId64 ", \"writers\": %zu}",
                  now, c.writers);
    emit(line);
  }
}

void RobotInterface::receive_loop() noexcept {
  OverrideReader& r = *reader_;
  while (!stop_.load(std::memory_order_acquire)) {
    (void)r.wait(kRxIdleNs);
    if (stop_.load(std::memory_order_acquire)) break;
    // Writers first: a sample is applied only when its writer is the pinned one (SR-13).
    if (r.writers_changed()) refresh_writers(rt::monotonic_now_ns());
    const std::size_t n = r.take();  // the reader's whole history (kOverrideReaderDepth)
    const std::int64_t rx = rt::monotonic_now_ns();
    // The earliest local time each override can have been made: its stamp as is on a shared
    // clock, else converted with the estimate of the controller's clock; never after its
    // receipt. No estimate: it cannot be aged, and is not applied.
    const bool shared = participant_.params().shared_clock;
    const link::ClockEstimate est = shared ? link::ClockEstimate{} : clock_.estimate(link::kStreamBitOverride);
    for (std::size_t i = 0; i < n; ++i) {
      if (!r.valid(i)) continue;
      if (!pin_.admits(r.writer(i))) {
        counters_.foreign_samples.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      const link::wire::VelocityOverride& o = r.sample(i);
      std::int64_t made = OverrideMonitor::kUnknownMadeNs;
      if (shared) {
        made = std::min(o.stamp_ns, rx);
      } else if (est.valid) {
        made = std::min(link::earliest_local_ns(o.stamp_ns, est), rx);
      }
      monitor_.on_sample(o, rx, made);
    }
    const link::ReaderEvents ev = r.take_events();
    if (ev.deadline_missed > 0) {
      counters_.deadline_missed.fetch_add(1, std::memory_order_relaxed);
      monitor_.on_fault(StopReason::kDeadlineMissed, rx);
    }
    if (ev.liveliness_lost) {
      counters_.liveliness_lost.fetch_add(1, std::memory_order_relaxed);
      monitor_.on_fault(StopReason::kLivelinessLost, rx);
    }
    if (ev.incompatible_qos > 0) {
      counters_.incompatible_qos.fetch_add(1, std::memory_order_relaxed);
      char line[kLineBytes];
      std::snprintf(line, sizeof line,
                    "{\"event\": \"incompatible_qos\", \"t_ns\": %" PRId64 ", \"policy_id\": %u}", rx,
                    static_cast<unsigned>(ev.incompatible_policy));
      emit(line);
    }
  }
}

void RobotInterface::write_trajectory_row(std::int64_t t, const core::RobotState& s, const AppliedCommand& cmd) noexcept {
  if (trajectory_caps_ < 0) {
    // Convention 3: cap<k>_ax..cap<k>_r for every link the robot reports (its first state).
    trajectory_caps_ = static_cast<int>(std::min<std::uint32_t>(s.capsule_count, core::kMaxCapsules));
    std::fputs("t_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,planned_vx_mps,planned_vy_mps,planned_vz_mps,"
               "command,protective_stop,speed_scale,override_seq,source_stamp_ns,rx_ns,override_stamp_ns,"
               "override_made_ns",
               trajectory_);
    for (int k = 0; k < trajectory_caps_; ++k) {
      std::fprintf(trajectory_, ",cap%d_ax,cap%d_ay,cap%d_az,cap%d_bx,cap%d_by,cap%d_bz,cap%d_r", k, k, k, k, k, k, k);
    }
    std::fputc('\n', trajectory_);
  }
  std::fprintf(trajectory_,
               "%" PRId64 ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s,%d,%.9g,%" PRIu64 ",%" PRId64 ",%" PRId64
               ",%" PRId64 ",%" PRId64,
               t, s.tcp_pos_m.x, s.tcp_pos_m.y, s.tcp_pos_m.z, s.tcp_vel_mps.x, s.tcp_vel_mps.y, s.tcp_vel_mps.z,
               s.planned_vel_mps.x, s.planned_vel_mps.y, s.planned_vel_mps.z, command_name(cmd.command),
               cmd.protective_stop ? 1 : 0, cmd.speed_scale, cmd.seq, cmd.source_stamp_ns, cmd.rx_ns, cmd.stamp_ns,
               cmd.made_ns);
  for (int k = 0; k < trajectory_caps_; ++k) {
    if (static_cast<std::uint32_t>(k) < s.capsule_count) {
      const core::Capsule& c = s.capsules[static_cast<std::size_t>(k)];
      std::fprintf(trajectory_, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", c.a_m.x, c.a_m.y, c.a_m.z, c.b_m.x, c.b_m.y,
                   c.b_m.z, c.radius_m);
    } else {
      std::fputs(",nan,nan,nan,nan,nan,nan,nan", trajectory_);  // the robot reported fewer links
    }
  }
  std::fputc('\n', trajectory_);
}

void RobotInterface::control_loop() noexcept {
  std::int64_t next = rt::monotonic_now_ns();
  link::wire::RobotState w{};
  while (!stop_.load(std::memory_order_acquire)) {
    const std::int64_t t = rt::monotonic_now_ns();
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
      write_trajectory_row(t, s, cmd);
    }
    {
      const std::lock_guard<std::mutex> lock(state_mu_);
      last_state_ = s;
      last_cmd_ = cmd;
    }
    next += params_.period_ns;
    rt::sleep_until_ns(next);
  }
  // Last period: brake under the shutdown stop for as long as the adapter needs is the robot
  // controller's job; the simulated robot just records the stop command once more.
  const AppliedCommand cmd = monitor_.tick(rt::monotonic_now_ns());
  (void)adapter_->step(cmd, rt::monotonic_now_ns());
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
    const link::ClockEstimate est = controller_clock();
    std::snprintf(line, sizeof line,
                  "{\"event\": \"state\", \"t_ns\": %" PRId64 ", \"tcp_pos_m\": [%.6f, %.6f, %.6f], "
                  "\"tcp_vel_mps\": [%.6f, %.6f, %.6f], \"command\": \"%s\", \"protective_stop\": %s, "
                  "\"override_seq\": %" PRIu64 ", \"source_stamp_ns\": %" PRId64 ", \"rx_ns\": %" PRId64
                  ", \"clock_valid\": %s, \"clock_offset_ns\": %" PRId64 ", \"clock_uncertainty_ns\": %" PRId64
                  ", \"override_delay_ns\": %" PRId64 "}",
                  s.stamp_ns, s.tcp_pos_m.x, s.tcp_pos_m.y, s.tcp_pos_m.z, s.tcp_vel_mps.x, s.tcp_vel_mps.y,
                  s.tcp_vel_mps.z, command_name(c.command), c.protective_stop ? "true" : "false", c.seq,
                  c.source_stamp_ns, c.rx_ns, est.valid ? "true" : "false", est.offset_ns, est.uncertainty_ns,
                  est.valid ? c.rx_ns - link::local_ns(c.stamp_ns, est) : -1);
    emit(line);
  }
}

}  // namespace cellguard::robot
