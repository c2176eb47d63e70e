#pragma once
// The whole runtime in one object, for the controller app: the ControlLoop on a LoopRunner
// thread, plus the service threads around it — the record writer (SR-11), the loop logger and
// the evidence writer (SR-12) — and the output ring the DDS publisher drains.
//
//   rt::Runtime rt;
//   if (auto s = rt.init(sup_params, loop_params, inputs); !s.ok()) { ...s.field, s.reason... }
//   if (auto r = rt.start(); !r.ok) { ...r.error, r.report... }
//   ... publisher thread: while (rt.outputs().try_pop(o)) write(o); ...
//   rt.shutdown();   // final stop -> loop stops -> record closed -> final evidence
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cellguard/core/params.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/rt/channels.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/rt/control_loop.hpp"
#include "cellguard/rt/loop_runner.hpp"
#include "cellguard/rt/params.hpp"
#include "cellguard/rt/realtime.hpp"

namespace spdlog {
class logger;
}

namespace cellguard::rt {

class RecordWriter;
class LoopLogger;
class EvidenceWriter;

struct RuntimeOptions {
  Clock* clock{nullptr};                   ///< nullptr = CLOCK_MONOTONIC
  const RealtimeSystem* realtime{nullptr}; ///< nullptr = the real OS
  std::shared_ptr<spdlog::logger> logger;  ///< nullptr = spdlog's default logger
  OutputNotifier* output_notifier{nullptr}; ///< woken after each output push (publisher's doorbell)
};

class Runtime {
 public:
  Runtime();
  ~Runtime();  ///< shutdown() if still running
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  /// Validates everything, allocates (and so prefaults) the output, record and event rings,
  /// opens the record log (when loop_params.record_path is set) and checks that the evidence
  /// file can be written. field of an error = the YAML key. Not RT; call once.
  [[nodiscard]] core::Status init(const core::SupervisorParams& supervisor_params, const LoopParams& loop_params,
                                  const LoopInputs& inputs, RuntimeOptions options = {});

  /// Starts the logger, record-writer and evidence threads, then the loop thread with its
  /// real-time start-up. Failed checks are logged (warn in permissive, error in enforce). On
  /// refusal the services are stopped again and the evidence says why. Not RT.
  StartResult start();

  /// Final stop and orderly end: requests the operator stop, waits up to final_stop_timeout_ns
  /// for it to be in the output ring, stops the loop, closes the record log with its End entry,
  /// writes the final evidence and stops the logger. Returns true when the final stop was
  /// handed to the publisher. The publisher should drain outputs() after this returns.
  bool shutdown(std::int64_t final_stop_timeout_ns = 500'000'000);

  /// The loop's output ring; exactly one consumer thread (the publisher) may pop.
  [[nodiscard]] OutputRing& outputs() noexcept { return *outputs_; }
  [[nodiscard]] ControlLoop& loop() noexcept { return *loop_; }
  [[nodiscard]] LoopRunner& runner() noexcept { return *runner_; }
  [[nodiscard]] const LoopParams& loop_params() const noexcept { return loop_params_; }

  /// The evidence document as it stands (what the evidence file gets). Not RT.
  [[nodiscard]] nlohmann::json evidence(bool final);

 private:
  LoopParams loop_params_{};
  core::SupervisorParams supervisor_params_{};
  RuntimeOptions options_{};
  std::unique_ptr<OutputRing> outputs_;
  std::unique_ptr<RecordRing> record_ring_;
  std::unique_ptr<EventRing> events_;
  std::unique_ptr<ControlLoop> loop_;
  std::unique_ptr<LoopRunner> runner_;
  std::unique_ptr<RecordWriter> record_writer_;
  std::unique_ptr<LoopLogger> logger_;
  std::unique_ptr<EvidenceWriter> evidence_;
  bool initialised_{false};
  bool started_{false};
  bool shut_down_{false};
  bool refused_{false};
  std::int64_t started_at_ns_{0};
};

}  // namespace cellguard::rt
