#include "cellguard/rt/control_loop.hpp"

#include <ctime>

namespace cellguard::rt {

using core::Status;
using core::StatusCode;
using core::StreamHealth;
using core::StreamId;

namespace {

constexpr std::size_t idx(StreamId s) noexcept { return static_cast<std::size_t>(s); }

constexpr std::uint32_t heartbeat_fault_bit(StreamId s) noexcept {
  switch (s) {
    case StreamId::kCamera:
      return core::kFaultCameraHeartbeat;
    case StreamId::kKinect:
      return core::kFaultKinectHeartbeat;
    case StreamId::kRobot:
      return core::kFaultLinkHeartbeat;
    default:
      return 0;  // the external tracker has no fault bit of its own: its health carries it
  }
}

void accumulate(StreamCounters& c, RecordVerdict v) noexcept {
  switch (v) {
    case RecordVerdict::kFresh:
      break;
    case RecordVerdict::kDuplicate:
      ++c.duplicates;
      break;
    case RecordVerdict::kStampStuck:
      ++c.stamp_stuck;
      break;
    case RecordVerdict::kOutOfOrder:
      ++c.out_of_order;
      break;
  }
}

}  // namespace

Status ControlLoop::init(const core::SupervisorParams& sp, const LoopParams& lp, const LoopInputs& inputs,
                         const LoopOutputs& outputs) noexcept {
  initialised_ = false;
  if (Status s = validate(lp); !s.ok()) {
    return s;
  }
  if (Status s = supervisor_.init(sp); !s.ok()) {
    return s;
  }
  if (lp.period_ns != sp.period_ns) {
    return Status::error(StatusCode::kInconsistent, "loop.period_ms",
                         "the runtime's and the supervisor's loop periods differ");
  }
  if (outputs.outputs == nullptr) {
    return Status::error(StatusCode::kInconsistent, "wiring.outputs", "the output ring is required");
  }
  if (inputs.camera != nullptr && inputs.camera_latest != nullptr) {
    return Status::error(StatusCode::kInconsistent, "wiring.camera", "give the camera a ring or a channel, not both");
  }
  if (inputs.robot != nullptr && inputs.robot_latest != nullptr) {
    return Status::error(StatusCode::kInconsistent, "wiring.robot", "give the robot a ring or a channel, not both");
  }
  const std::array<bool, core::kStreamCount> connected{
      inputs.camera != nullptr || inputs.camera_latest != nullptr, inputs.kinect != nullptr,
      inputs.robot != nullptr || inputs.robot_latest != nullptr, inputs.external != nullptr};
  static constexpr const char* kRequiredKey[core::kStreamCount] = {
      "watchdog.camera.required", "watchdog.kinect.required", "watchdog.robot.required",
      "watchdog.external_skeleton.required"};
  for (std::size_t s = 0; s < core::kStreamCount; ++s) {
    if (sp.streams[s].required && !connected[s]) {
      return Status::error(StatusCode::kInconsistent, kRequiredKey[s],
                           "the stream is required but no producer is connected to it");
    }
    StreamWatchdogConfig wc;
    wc.enabled = connected[s];
    wc.max_age_ns = sp.streams[s].max_age_ns;
    wc.future_tolerance_ns = sp.future_tolerance_ns;
    watchdogs_[s].configure(wc);
    prev_health_[s] = watchdogs_[s].evaluate(0);
    heartbeat_verdicts_[s] = HeartbeatVerdict::kAlive;
  }
  loop_params_ = lp;
  in_ = inputs;
  out_ = outputs;
  started_ = false;
  first_tick_ns_ = 0;
  prev_mode_ = core::SafetyMode::kProtectiveStop;
  prev_sup_state_ = core::SupervisorState::kStartup;
  prev_faults_ = 0;
  output_dropping_ = false;
  gap_pending_ = false;
  gap_ = {};
  status_ = {};
  final_stop_requested_.store(false, std::memory_order_release);
  final_stop_sent_.store(false, std::memory_order_release);
  final_stop_logged_ = false;
  initialised_ = true;
  return Status::success();
}

void ControlLoop::request_final_stop() noexcept { final_stop_requested_.store(true, std::memory_order_release); }

std::size_t ControlLoop::read_skeletons(SkeletonRing* ring,
                                        std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick>& buf,
                                        StreamId s, std::int64_t now_ns) noexcept {
  if (ring == nullptr) {
    return 0;
  }
  StreamCounters& c = status_.streams[idx(s)];
  // A backlog beyond what core takes per tick means the loop fell behind: keep the newest
  // frames (freshness matters more to the filters than completeness) and count the rest.
  const std::size_t avail = ring->read_available();
  if (avail > core::kMaxSkeletonFramesPerTick) {
    c.skipped += ring->skip(avail - core::kMaxSkeletonFramesPerTick);
  }
  std::size_t n = 0;
  while (n < core::kMaxSkeletonFramesPerTick && ring->try_pop(buf[n])) {
    ++c.received;
    if (core::is_rejected(buf[n].flags)) {
      ++n;  // a source's rejection marker: no data for the watchdog, the supervisor marks the stream invalid
      continue;
    }
    const RecordVerdict v = watchdogs_[idx(s)].observe(buf[n].seq, buf[n].stamp_ns, now_ns);
    accumulate(c, v);
    if (v == RecordVerdict::kFresh) {
      ++n;  // a flagged record (duplicate, stuck or implausible stamp) is dropped: overwritten by the next pop
    }
  }
  c.consumed += n;
  return n;
}

void ControlLoop::check_heartbeat_of(const HeartbeatSource* hb, StreamId s, std::int64_t now_ns, std::uint64_t tick,
                                     core::InputHealth& health) noexcept {
  if (hb == nullptr || !watchdogs_[idx(s)].enabled()) {
    return;  // no heartbeat given, or no producer connected to this stream
  }
  const HeartbeatVerdict v =
      check_heartbeat(hb->sample(), now_ns, loop_params_.heartbeat_timeout_ns, first_tick_ns_);
  if (v != heartbeat_verdicts_[idx(s)]) {
    LoopEvent e;
    e.kind = LoopEventKind::kHeartbeat;
    e.stream = static_cast<std::uint8_t>(s);
    e.from = static_cast<std::uint8_t>(heartbeat_verdicts_[idx(s)]);
    e.to = static_cast<std::uint8_t>(v);
    e.t_ns = now_ns;
    e.tick = tick;
    emit(e);
    heartbeat_verdicts_[idx(s)] = v;
  }
  if (v == HeartbeatVerdict::kAlive) {
    return;
  }
  ++status_.streams[idx(s)].heartbeat_faults;
  // The producer cannot be trusted: its stream is at least stale, and for the built-in
  // streams the fault bit names the thread (reason kReasonHeartbeat).
  StreamHealth& h = health.stream[idx(s)];
  if (core::severity(h) < core::severity(StreamHealth::kStale)) {
    h = StreamHealth::kStale;
  }
  if (supervisor_.params().streams[idx(s)].required) {
    health.faults |= heartbeat_fault_bit(s);
  }
}

void ControlLoop::emit(const LoopEvent& e) noexcept {
  if (out_.events != nullptr) {
    (void)out_.events->try_push(e);  // a full ring counts the drop; the logger reports it
  }
}

void ControlLoop::emit_changes(const TickContext& ctx, const core::InputHealth& health,
                               const core::TickOutputs& out) noexcept {
  LoopEvent e;
  e.t_ns = ctx.now_ns;
  e.tick = ctx.tick;
  if (!started_) {
    started_ = true;
    e.kind = LoopEventKind::kStarted;
    e.reasons = out.state.reasons;
    emit(e);
  }
  if (out.state.mode != prev_mode_) {
    e.kind = LoopEventKind::kModeChanged;
    e.from = static_cast<std::uint8_t>(prev_mode_);
    e.to = static_cast<std::uint8_t>(out.state.mode);
    e.reasons = out.state.reasons;
    emit(e);
    prev_mode_ = out.state.mode;
  }
  const core::SupervisorState st = supervisor_.state();
  if (st != prev_sup_state_) {
    e.kind = LoopEventKind::kSupervisorState;
    e.from = static_cast<std::uint8_t>(prev_sup_state_);
    e.to = static_cast<std::uint8_t>(st);
    e.reasons = out.state.reasons;
    emit(e);
    prev_sup_state_ = st;
  }
  for (std::size_t s = 0; s < core::kStreamCount; ++s) {
    if (health.stream[s] != prev_health_[s]) {
      e.kind = LoopEventKind::kStreamHealth;
      e.stream = static_cast<std::uint8_t>(s);
      e.from = static_cast<std::uint8_t>(prev_health_[s]);
      e.to = static_cast<std::uint8_t>(health.stream[s]);
      e.reasons = out.state.reasons;
      emit(e);
      prev_health_[s] = health.stream[s];
    }
  }
  if (health.faults != prev_faults_) {
    e.kind = LoopEventKind::kFaultsChanged;
    e.stream = 0;
    e.from = 0;
    e.to = 0;
    e.reasons = prev_faults_;
    e.value = health.faults;
    emit(e);
    prev_faults_ = health.faults;
  }
}

void ControlLoop::record_tick(const core::TickInputs& in, const TickContext& ctx,
                              const core::TickOutputs& out) noexcept {
  RecordRing& ring = *out_.record;
  const std::size_t n_cam = in.camera != nullptr ? 1 : 0;
  const std::size_t n_rob = in.robot != nullptr ? 1 : 0;
  const std::size_t entries = n_cam + in.kinect_count + in.external_count + n_rob + 1;
  const std::size_t need = entries + (gap_pending_ ? 1 : 0);
  if (ring.write_available() < need) {
    // Never lose data silently: count it, and mark the gap in the log before the next tick
    // that fits (SR-11). The End entry reports a gap still open at shutdown.
    if (!gap_pending_) {
      gap_pending_ = true;
      gap_ = {};
      gap_.first_tick = ctx.tick;
      ++status_.record_gaps;
      LoopEvent e;
      e.kind = LoopEventKind::kRecordGap;
      e.t_ns = ctx.now_ns;
      e.tick = ctx.tick;
      e.value = ctx.tick;
      emit(e);
    }
    ++gap_.ticks_lost;
    gap_.entries_lost += entries;
    ++status_.record_ticks_lost;
    ring.count_drop(entries);
    return;
  }
  if (gap_pending_) {
    (void)ring.try_emplace([this](record::RecordSlot& slot) noexcept { record::fill_slot(slot, gap_); });
    gap_pending_ = false;
  }
  if (in.camera != nullptr) {
    (void)ring.try_emplace([&in](record::RecordSlot& slot) noexcept {
      record::fill_slot(slot, record::EntryKind::kCamera, *in.camera);
    });
  }
  for (std::size_t i = 0; i < in.kinect_count; ++i) {
    (void)ring.try_emplace([&in, i](record::RecordSlot& slot) noexcept {
      record::fill_slot(slot, record::EntryKind::kKinect, in.kinect[i]);
    });
  }
  for (std::size_t i = 0; i < in.external_count; ++i) {
    (void)ring.try_emplace([&in, i](record::RecordSlot& slot) noexcept {
      record::fill_slot(slot, record::EntryKind::kExternal, in.external[i]);
    });
  }
  if (in.robot != nullptr) {
    (void)ring.try_emplace([&in](record::RecordSlot& slot) noexcept {
      record::fill_slot(slot, record::EntryKind::kRobot, *in.robot);
    });
  }
  (void)ring.try_emplace([&](record::RecordSlot& slot) noexcept {
    record::TickEntry t;
    t.tick = ctx.tick;
    t.now_ns = ctx.now_ns;
    t.health = in.health;
    t.n_camera = static_cast<std::uint8_t>(n_cam);
    t.n_kinect = static_cast<std::uint8_t>(in.kinect_count);
    t.n_external = static_cast<std::uint8_t>(in.external_count);
    t.n_robot = static_cast<std::uint8_t>(n_rob);
    t.outputs = out;
    record::fill_slot(slot, t);
  });
  ++status_.record_ticks_recorded;
}

void ControlLoop::tick(TickContext& ctx) noexcept {
  const std::int64_t now = ctx.now_ns;
  if (!initialised_) {
    return;  // init() failed or was not called: the app must not run the loop (nothing is output)
  }
  if (first_tick_ns_ == 0) {
    first_tick_ns_ = now;
  }

  // ---- read inputs ------------------------------------------------------------------------------
  core::TickInputs in;
  {
    StreamCounters& c = status_.streams[idx(StreamId::kCamera)];
    std::size_t n = 0;
    bool rejected = false;
    if (in_.camera != nullptr) {
      n = in_.camera->drain_latest_keep(camera_, camera_rejected_, rejected, is_rejected_record<core::ObstacleFrame>);
    } else if (in_.camera_latest != nullptr) {
      n = in_.camera_latest->try_read_new(camera_) ? 1 : 0;
    }
    if (n > 0) {
      c.received += n;
      c.superseded += n - 1;
      if (!core::is_rejected(camera_.flags)) {
        const RecordVerdict v = watchdogs_[idx(StreamId::kCamera)].observe(camera_.seq, camera_.stamp_ns, now);
        accumulate(c, v);
        if (v == RecordVerdict::kFresh) {  // flagged records are dropped; the health says why
          in.camera = &camera_;
          ++c.consumed;
        }
      }
      if (rejected) {
        in.camera = &camera_rejected_;  // a source rejected a record: it must reach the supervisor (SR-01)
      }
    }
  }
  in.kinect_count = read_skeletons(in_.kinect, kinect_, StreamId::kKinect, now);
  in.kinect = in.kinect_count > 0 ? kinect_.data() : nullptr;
  in.external_count = read_skeletons(in_.external, external_, StreamId::kExternalSkeleton, now);
  in.external = in.external_count > 0 ? external_.data() : nullptr;
  {
    StreamCounters& c = status_.streams[idx(StreamId::kRobot)];
    std::size_t n = 0;
    bool rejected = false;
    if (in_.robot != nullptr) {
      n = in_.robot->drain_latest_keep(robot_, robot_rejected_, rejected, is_rejected_record<core::RobotState>);
    } else if (in_.robot_latest != nullptr) {
      n = in_.robot_latest->try_read_new(robot_) ? 1 : 0;
    }
    if (n > 0) {
      c.received += n;
      c.superseded += n - 1;
      if (!core::is_rejected(robot_.flags)) {
        const RecordVerdict v = watchdogs_[idx(StreamId::kRobot)].observe(robot_.seq, robot_.stamp_ns, now);
        accumulate(c, v);
        if (v == RecordVerdict::kFresh) {  // flagged records are dropped; the health says why
          in.robot = &robot_;
          ++c.consumed;
        }
      }
      if (rejected) {
        in.robot = &robot_rejected_;  // a source rejected a record: it must reach the supervisor (SR-01)
      }
    }
  }

  core::InputHealth health;
  for (std::size_t s = 0; s < core::kStreamCount; ++s) {
    health.stream[s] = watchdogs_[s].evaluate(now);
  }
  health.faults = ctx.loop_faults;
  check_heartbeat_of(in_.camera_heartbeat, StreamId::kCamera, now, ctx.tick, health);
  check_heartbeat_of(in_.kinect_heartbeat, StreamId::kKinect, now, ctx.tick, health);
  check_heartbeat_of(in_.link_heartbeat, StreamId::kRobot, now, ctx.tick, health);
  check_heartbeat_of(in_.external_heartbeat, StreamId::kExternalSkeleton, now, ctx.tick, health);
  const bool final_stop = final_stop_requested_.load(std::memory_order_acquire);
  if (final_stop) {
    health.faults |= core::kFaultOperatorStop;
  }
  in.health = health;
  const std::int64_t t_read = ctx.clock->now_ns();

  // ---- core -------------------------------------------------------------------------------------
  const core::TickOutputs out = supervisor_.step(in, now);
  const std::int64_t t_core = ctx.clock->now_ns();

  // ---- hand-off ---------------------------------------------------------------------------------
  const bool pushed = out_.outputs->try_push(out);
  if (pushed) {
    ++status_.outputs_pushed;
    output_dropping_ = false;
    if (out_.notify != nullptr) {
      out_.notify->outputs_ready();
    }
  } else if (!output_dropping_) {
    output_dropping_ = true;  // log the first drop of a burst only
    LoopEvent e;
    e.kind = LoopEventKind::kOutputDropped;
    e.t_ns = now;
    e.tick = ctx.tick;
    e.value = out_.outputs->dropped();
    emit(e);
  }
  if (final_stop && !final_stop_logged_) {
    final_stop_logged_ = true;
    LoopEvent e;
    e.kind = LoopEventKind::kFinalStopRequested;
    e.t_ns = now;
    e.tick = ctx.tick;
    emit(e);
  }
  if (final_stop && pushed && out.command.command == core::OverrideCommand::kStop &&
      (out.state.reasons & core::kReasonOperatorStop) != 0U && !final_stop_sent_.load(std::memory_order_relaxed)) {
    final_stop_sent_.store(true, std::memory_order_release);
    LoopEvent e;
    e.kind = LoopEventKind::kFinalStopSent;
    e.t_ns = now;
    e.tick = ctx.tick;
    e.value = out.command.seq;
    emit(e);
  }
  if (out_.record != nullptr) {
    record_tick(in, ctx, out);
  }
  emit_changes(ctx, health, out);

  status_.tick = ctx.tick;
  status_.now_ns = now;
  status_.mode = out.state.mode;
  status_.supervisor_state = supervisor_.state();
  status_.final_stop_requested = final_stop ? 1 : 0;
  status_.final_stop_sent = final_stop_sent_.load(std::memory_order_relaxed) ? 1 : 0;
  status_.faults = health.faults;
  status_.health = health;
  status_.reasons = out.state.reasons;
  status_.supervisor = supervisor_.counters();
  status_channel_.write(status_);
  const std::int64_t t_end = ctx.clock->now_ns();

  ctx.stage_ns[static_cast<std::size_t>(Stage::kReadInputs)] = t_read - now;
  ctx.stage_ns[static_cast<std::size_t>(Stage::kCoreStep)] = t_core - t_read;
  ctx.stage_ns[static_cast<std::size_t>(Stage::kHandoff)] = t_end - t_core;
}

bool ControlLoop::read_status(LoopStatus& out) noexcept {
  std::lock_guard<std::mutex> lock(status_mutex_);
  if (status_channel_.try_read_new(status_read_)) {
    status_valid_ = true;
  }
  if (status_valid_) {
    out = status_read_;
  }
  return status_valid_;
}

RingDrops ControlLoop::ring_drops() const noexcept {
  RingDrops d;
  if (in_.camera != nullptr) d.camera = in_.camera->dropped();
  if (in_.kinect != nullptr) d.kinect = in_.kinect->dropped();
  if (in_.external != nullptr) d.external = in_.external->dropped();
  if (in_.robot != nullptr) d.robot = in_.robot->dropped();
  if (out_.outputs != nullptr) d.outputs = out_.outputs->dropped();
  if (out_.record != nullptr) d.record = out_.record->dropped();
  if (out_.events != nullptr) d.events = out_.events->dropped();
  return d;
}

record::EndEntry ControlLoop::record_totals() const noexcept {
  record::EndEntry e;
  e.ticks_recorded = status_.record_ticks_recorded;
  e.last_tick = status_.tick;
  e.gaps = status_.record_gaps;
  e.ticks_lost = status_.record_ticks_lost;
  e.unrecorded_tail_ticks = gap_pending_ ? gap_.ticks_lost : 0;
  return e;
}

bool stop_with_final_stop(LoopRunner& runner, ControlLoop& loop, std::int64_t timeout_ns) noexcept {
  loop.request_final_stop();
  const std::int64_t deadline = monotonic_now_ns() + timeout_ns;
  while (runner.running() && !loop.final_stop_sent() && monotonic_now_ns() < deadline) {
    sleep_for_ns(200'000);
  }
  runner.stop();
  return loop.final_stop_sent();
}

}  // namespace cellguard::rt
