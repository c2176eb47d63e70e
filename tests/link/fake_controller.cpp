// cellguard-test-controller: a stand-in for the controller's output side in the link tests. A
// 1 kHz "loop" thread pushes TickOutputs into an rt::SpscRing and rings the doorbell; the real
// OutputPublisher publishes them. Overrides follow a known pattern (f(seq), below) so a reader
// can check them intact; --mode injects the faults the robot interface must catch:
//   normal | nan (non-finite velocity) | overspeed (|v| = 2x the limit) | backwards (seq jumps
//   back) | scale (speed_scale 1.5), each from override number --after on.
// Prints {"event": "matched"} once a reader matched and {"event": "fault", "t_ns": ...} when the
// first faulty override is handed to the publisher.
#include <CLI/CLI.hpp>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "cellguard/config/config.hpp"
#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/publisher.hpp"
#include "cellguard/rt/spsc_ring.hpp"
#include "child_process.hpp"
#include "override_pattern.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellguard-test-controller"};
  std::string config_path;
  std::string mode = "normal";
  std::uint64_t after = 0;
  std::uint64_t count = 0;
  double rate_hz = 1000.0;
  std::string command = "follow";
  std::string role = "controller";
  std::uint64_t seq_base = 0;
  app.add_option("--config", config_path)->required();
  app.add_option("--mode", mode);
  app.add_option("--after", after);
  app.add_option("--count", count, "stop after this many overrides (0 = until signal)");
  app.add_option("--rate-hz", rate_hz);
  app.add_option("--command", command, "follow | velocity | stop");
  app.add_option("--role", role, "DDS Security identity to run as (a folder of the cell's PKI)");
  app.add_option("--seq-base", seq_base, "first sequence number - 1 (tells two controllers' overrides apart)");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  auto loaded = cellguard::config::load_file(config_path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    return 2;
  }
  loaded.config->link.security.role = role;
  const auto& cfg = *loaded.config;
  using Ring = cellguard::rt::SpscRing<cellguard::core::TickOutputs, 64>;
  auto ring = std::make_unique<Ring>();
  cellguard::link::RingSource<cellguard::core::TickOutputs, Ring> source(*ring);
  cellguard::link::Doorbell bell;
  cellguard::link::Participant participant(cfg.link);
  cellguard::link::OutputPublisher::Sources src;
  src.outputs = &source;
  src.doorbell = &bell;
  cellguard::link::OutputPublisher pub(participant, src);
  pub.start();
  // Answers the robot interface's clock probes, as the controller does (its overrides are aged
  // by that estimate).
  cellguard::link::ClockSyncOptions co;
  co.own_streams = cellguard::link::kStreamBitOverride;
  cellguard::link::ClockSync clock(participant, co);
  clock.start();

  const auto cmd = command == "velocity" ? cellguard::core::OverrideCommand::kVelocity
                   : command == "stop"   ? cellguard::core::OverrideCommand::kStop
                                         : cellguard::core::OverrideCommand::kFollowPath;
  const double limit = cfg.robot.max_tcp_speed_mps;
  const auto period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  bool matched = false;
  bool fault_printed = false;
  std::int64_t next = cellguard::test::mono_ns();
  std::uint64_t seq = 0;
  while (g_stop == 0 && (count == 0 || seq < count)) {
    if (!matched && pub.override_writer().matched_readers() > 0) {
      matched = true;
      std::printf("{\"event\": \"matched\", \"t_ns\": %" PRId64 "}\n", cellguard::test::mono_ns());
      std::fflush(stdout);
    }
    ++seq;
    cellguard::core::TickOutputs out =
        cellguard::test::pattern_outputs(seq_base + seq, cmd, cellguard::test::mono_ns());
    const bool faulty = mode != "normal" && seq > after;
    if (faulty) {
      if (mode == "nan") out.command.tcp_vel_mps.y = std::nan("");
      if (mode == "overspeed") out.command.tcp_vel_mps = {2.0 * limit, 0.0, 0.0};
      if (mode == "scale") out.command.speed_scale = 1.5;
      if (mode == "backwards") out.command.seq = seq - after;  // jumps back once, then counts up again
    }
    if (faulty && !fault_printed) {
      fault_printed = true;
      std::printf("{\"event\": \"fault\", \"t_ns\": %" PRId64 ", \"seq\": %" PRIu64 "}\n", out.command.stamp_ns, seq);
      std::fflush(stdout);
    }
    (void)ring->try_push(out);  // a full ring counts the drop
    bell.ring();
    next += period_ns;
    cellguard::test::sleep_until_ns(next);
  }
  pub.stop();
  std::printf("{\"event\": \"done\", \"overrides\": %" PRIu64 ", \"errors\": %" PRIu64 "}\n",
              pub.counters().overrides.load(), pub.counters().write_errors.load());
  std::fflush(stdout);
  return 0;
}
