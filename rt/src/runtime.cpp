#include "cellguard/rt/runtime.hpp"

#include <spdlog/spdlog.h>

#include "cellguard/rt/evidence.hpp"
#include "cellguard/rt/loop_logger.hpp"
#include "cellguard/rt/record_writer.hpp"

namespace cellguard::rt {

Runtime::Runtime() = default;

Runtime::~Runtime() {
  if (started_ && !shut_down_) {
    shutdown();
  }
}

core::Status Runtime::init(const core::SupervisorParams& sp, const LoopParams& lp, const LoopInputs& inputs,
                           RuntimeOptions options) {
  if (initialised_) {
    return core::Status::error(core::StatusCode::kInconsistent, "wiring.runtime", "init() called twice");
  }
  options_ = std::move(options);
  if (!options_.logger) {
    options_.logger = spdlog::default_logger();
  }
  loop_params_ = lp;
  supervisor_params_ = sp;
  // Value-initialised rings: their memory is touched here, before mlockall and the loop.
  outputs_ = std::make_unique<OutputRing>();
  events_ = std::make_unique<EventRing>();
  if (!lp.record_path.empty()) {
    record_ring_ = std::make_unique<RecordRing>();
  }
  loop_ = std::make_unique<ControlLoop>();
  LoopOutputs outs;
  outs.outputs = outputs_.get();
  outs.notify = options_.output_notifier;
  outs.events = events_.get();
  outs.record = record_ring_.get();
  if (core::Status s = loop_->init(sp, lp, inputs, outs); !s.ok()) {
    return s;
  }
  if (!lp.record_path.empty()) {
    record_writer_ = std::make_unique<RecordWriter>();
    if (core::Status s = record_writer_->open(lp.record_path, sp); !s.ok()) {
      options_.logger->error("record log: {}", record_writer_->last_error());
      return s;
    }
  }
  Clock& clock = options_.clock != nullptr ? *options_.clock : monotonic_clock();
  runner_ = std::make_unique<LoopRunner>(*loop_, lp, clock,
                                         options_.realtime != nullptr ? *options_.realtime : os_realtime_system());
  logger_ = std::make_unique<LoopLogger>(*events_, options_.logger);
  if (!lp.evidence_path.empty()) {
    evidence_ = std::make_unique<EvidenceWriter>(lp.evidence_path, lp.evidence_period_ns,
                                                 [this](bool final) { return evidence(final); });
    if (!evidence_->write_now(false)) {
      options_.logger->error("evidence: {}", evidence_->last_error());
      return core::Status::error(core::StatusCode::kInconsistent, "evidence.path",
                                 "cannot write the timing evidence file");
    }
  }
  initialised_ = true;
  return core::Status::success();
}

nlohmann::json Runtime::evidence(bool final) {
  nlohmann::json j = realtime_to_json(runner_->realtime_report());
  if (refused_) {
    j["real_time_reasons"].push_back("the loop did not run: enforce mode refused the start-up");
  }
  j["host"] = host_to_json();
  j["loop_params"] = {{"period_ns", loop_params_.period_ns},
                      {"priority", loop_params_.priority},
                      {"cpu", loop_params_.cpu},
                      {"realtime_mode", to_string(loop_params_.realtime_mode)},
                      {"max_consecutive_overruns", loop_params_.max_consecutive_overruns},
                      {"overrun_clear_ticks", loop_params_.overrun_clear_ticks},
                      {"heartbeat_timeout_ns", loop_params_.heartbeat_timeout_ns},
                      {"stack_bytes", loop_params_.stack_bytes},
                      {"stack_prefault_bytes", loop_params_.stack_prefault_bytes},
                      {"heap_prefault_bytes", loop_params_.heap_prefault_bytes},
                      {"allocation_strict", loop_params_.allocation_strict}};
  j["timing"] = timing_to_json(runner_->evidence(), loop_params_);
  j["loop"] = loop_to_json(*loop_);
  if (record_writer_) {
    const RecordWriterStats s = record_writer_->stats();
    j["record"] = {{"path", loop_params_.record_path},
                   {"entries_written", s.entries},
                   {"ticks_written", s.ticks},
                   {"bytes_written", s.bytes},
                   {"write_errors", s.write_errors},
                   {"last_error", record_writer_->last_error()}};
  } else {
    j["record"] = {{"path", ""}, {"enabled", false}};
  }
  j["log"] = {{"events_logged", logger_->logged()}, {"events_dropped", events_->dropped()}};
  (void)final;
  return j;
}

StartResult Runtime::start() {
  StartResult r;
  if (!initialised_ || started_) {
    r.error = initialised_ ? "runtime already started" : "runtime not initialised";
    return r;
  }
  logger_->start();
  if (record_writer_) {
    record_writer_->start(*record_ring_);
  }
  r = runner_->start();
  const RealtimeReport& rep = r.report;
  for (std::size_t i = 0; i < rep.count; ++i) {
    const RealtimeCheck& c = rep.checks[i];
    if (c.ok) {
      options_.logger->info("real-time start-up: {}: {}", c.name.data(), c.detail.data());
    } else if (rep.mode == RealtimeMode::kEnforce) {
      options_.logger->error("real-time start-up: {}: {}", c.name.data(), c.detail.data());
    } else {
      options_.logger->warn("real-time start-up: {}: {} (permissive mode: running, marked not real-time)",
                            c.name.data(), c.detail.data());
    }
  }
  if (!r.ok) {
    refused_ = true;
    options_.logger->error("control loop not started: {}", r.error);
    if (record_writer_) {
      (void)record_writer_->finish(*record_ring_, loop_->record_totals());
    }
    if (evidence_) {
      (void)evidence_->write_now(true);
    }
    logger_->stop();
    shut_down_ = true;
    return r;
  }
  if (!rep.real_time) {
    options_.logger->warn("this run is NOT real-time (see the evidence file's real_time_reasons)");
  }
  if (evidence_) {
    evidence_->start();
  }
  started_ = true;
  return r;
}

bool Runtime::shutdown(std::int64_t final_stop_timeout_ns) {
  if (!started_ || shut_down_) {
    return loop_ && loop_->final_stop_sent();
  }
  shut_down_ = true;
  const bool sent = stop_with_final_stop(*runner_, *loop_, final_stop_timeout_ns);
  if (!sent) {
    options_.logger->error("final stop was not handed to the publisher within {} ms (output ring full?)",
                           static_cast<double>(final_stop_timeout_ns) / 1e6);
  }
  if (record_writer_) {
    if (!record_writer_->finish(*record_ring_, loop_->record_totals())) {
      options_.logger->error("record log incomplete: {}", record_writer_->last_error());
    }
  }
  logger_->stop();
  if (evidence_ && !evidence_->stop()) {
    options_.logger->error("evidence: {}", evidence_->last_error());
  }
  return sent;
}

}  // namespace cellguard::rt
