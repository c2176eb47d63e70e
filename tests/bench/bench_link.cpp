// Override latency benchmark (issues 5 and 11): loop hand-off -> robot-interface receipt over
// loopback DDS at 1 kHz, plain DDS and DDS Security (signed; signed + encrypted) side by side in
// one run, with Cyclone's own ddsperf (ping/pong at 1 kHz, half the round trip, plain) as anchor.
//   cellguard-bench-link [--samples N] [--rounds R] [--modes plain,sign,encrypt] [--pki DIR]
//                        [--no-ddsperf] [--direct] [--listener] [--poll-us N] [--json FILE]
// Per mode: override latency p50/p99/max; CPU of the controller side (this process: loop thread,
// publisher thread, Cyclone's threads) and of the robot side (the receiving process) per 1 kHz
// stream, as % of one core; heap allocations per write on the writing thread and per sample
// taken on the receiving thread. The modes run interleaved in R rounds (N/R samples each), so a
// change of the machine's load during the run does not favour one mode. The PKI is made by
// toolchain/make-pki.sh in a temporary folder (or --pki DIR).
// --listener: the robot side takes samples in a DDS listener (Cyclone's receive thread).
// --poll-us N: the publisher polls the ring every N us instead of sleeping on the doorbell.
// --direct writes on the loop thread itself (a breakdown figure: the cost of the hand-off).
// The controller side runs here: a 1 kHz "loop" thread stamps each TickOutputs with its
// CLOCK_MONOTONIC hand-off time (override stamp_ns), pushes it into an rt::SpscRing and rings the
// doorbell; the real OutputPublisher writes it. The robot side is this executable re-run with
// --role robot: the robot interface's receive path (same QoS, waitset, dds_take), which records
// receipt - stamp per sample (one host, one clock) and prints the percentiles.
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <dds/dds.h>

#include "cellguard/config/config.hpp"
#include "cellguard/link/publisher.hpp"
#include "cellguard/link/qos.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/rt/alloc_guard.hpp"
#include "cellguard/rt/spsc_ring.hpp"
#include "link/child_process.hpp"
#include "link/override_pattern.hpp"
#include "bench/callgrind_mode.hpp"
#include "cellguard/link/mapping.hpp"

namespace {

using cellguard::test::mono_ns;

struct Percentiles {
  double p50_us{0};
  double p99_us{0};
  double max_us{0};
  std::size_t n{0};
};

Percentiles percentiles(std::vector<std::int64_t> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&v](double q) { return static_cast<double>(v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]) / 1e3; };
  p.p50_us = at(0.50);
  p.p99_us = at(0.99);
  p.max_us = static_cast<double>(v.back()) / 1e3;
  p.n = v.size();
  return p;
}

double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

/// A cell for one mode: "plain" (security off), "sign" or "encrypt" with the PKI in pki_dir.
std::string write_config(const std::string& mode, const std::string& pki_dir, int round) {
  const auto dir = std::filesystem::temp_directory_path() / ("cellguard-bench-link-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = (dir / (mode + "-" + std::to_string(round) + ".yaml")).string();
  std::ofstream f(path);
  f << "cell: {name: bench}\nloop: {realtime_mode: permissive}\ncamera: {enabled: false}\n"
    << "kinect: {enabled: false}\nwatchdog: {camera: {required: false}, kinect: {required: false}}\n"
    << "link:\n  partition: bench-" << getpid() << "-" << mode << "-" << round << "\n  publish_safety_state: false\n"
    << "  dds_config: '" << cellguard::test::loopback_dds_config() << "'\n";
  if (mode == "plain") {
    f << "  security: {enabled: false}\n";
  } else {
    f << "  security:\n    identity_ca: " << pki_dir << "/identity_ca.pem\n    permissions_ca: " << pki_dir
      << "/permissions_ca.pem\n    governance: " << pki_dir
      << (mode == "encrypt" ? "/governance_encrypt.p7s" : "/governance.p7s") << "\n    identity_certificate: " << pki_dir
      << "/{role}/identity.pem\n    private_key: " << pki_dir << "/{role}/identity_key.pem\n    permissions: " << pki_dir
      << "/{role}/permissions.p7s\n    crypto: " << mode << "\n";
  }
  return path;
}

struct ListenerState {
  std::vector<std::int64_t>* lat;
  std::size_t samples;
  std::size_t warm{0};
  std::atomic<std::int64_t> last_rx{0};
};

void on_data(dds_entity_t rd, void* arg) {
  auto* st = static_cast<ListenerState*>(arg);
  cellguard::link::wire::VelocityOverride buf[cellguard::link::kOverrideReaderDepth];
  void* ptrs[cellguard::link::kOverrideReaderDepth];
  dds_sample_info_t infos[cellguard::link::kOverrideReaderDepth];
  for (std::size_t i = 0; i < cellguard::link::kOverrideReaderDepth; ++i) ptrs[i] = &buf[i];
  const int n = dds_take(rd, ptrs, infos, cellguard::link::kOverrideReaderDepth, cellguard::link::kOverrideReaderDepth);
  const std::int64_t rx = mono_ns();
  if (n > 0) st->last_rx = rx;
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    if (st->warm < 200) {
      ++st->warm;
      continue;
    }
    if (st->lat->size() < st->samples) st->lat->push_back(rx - buf[i].stamp_ns);
  }
}

// Robot side: the receive path of cellguard::robot::RobotInterface, timing each sample.
int run_robot(const std::string& config, std::size_t samples, bool listener) {
  auto loaded = cellguard::config::load_file(config);
  if (!loaded.ok()) return 2;
  loaded.config->link.security.role = "robot";
  cellguard::link::Participant part(loaded.config->link);
  const auto q = cellguard::link::make_qos(cellguard::link::Topic::kVelocityOverride, cellguard::link::Role::kReader,
                                           part.params());
  cellguard::link::Entity rd(dds_create_reader(part.subscriber(), part.topic(cellguard::link::Topic::kVelocityOverride),
                                               q.get(), nullptr));
  dds_set_status_mask(rd.get(), DDS_DATA_AVAILABLE_STATUS);
  cellguard::link::Entity ws(dds_create_waitset(part.participant()));
  dds_waitset_attach(ws.get(), rd.get(), 0);
  std::vector<std::int64_t> lat;
  lat.reserve(samples);
  if (listener) {
    // Samples handled on Cyclone's receive thread (no extra wake-up of a thread of ours).
    ListenerState st{&lat, samples};
    dds_listener_t* l = dds_create_listener(&st);
    dds_lset_data_available(l, on_data);
    dds_set_listener(rd.get(), l);
    dds_delete_listener(l);
    std::printf("ready\n");
    std::fflush(stdout);
    const std::int64_t t_give_up = mono_ns() + 120'000'000'000;
    while (mono_ns() < t_give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::int64_t lr = st.last_rx.load();
      if (lr != 0 && mono_ns() - lr > 2'000'000'000) break;
    }
    dds_set_listener(rd.get(), nullptr);
    const Percentiles p = percentiles(lat);
    std::printf("result n=%zu p50_us=%.2f p99_us=%.2f max_us=%.2f\n", p.n, p.p50_us, p.p99_us, p.max_us);
    std::fflush(stdout);
    return 0;
  }
  std::printf("ready\n");
  std::fflush(stdout);
  cellguard::link::wire::VelocityOverride buf[cellguard::link::kOverrideReaderDepth];
  void* ptrs[cellguard::link::kOverrideReaderDepth];
  dds_sample_info_t infos[cellguard::link::kOverrideReaderDepth];
  const std::int64_t give_up = mono_ns() + 120'000'000'000;
  std::size_t warm = 0;
  std::int64_t last_rx = 0;
  // CPU and receiving-thread allocations over the measured samples (after the warm-up).
  double cpu0 = 0.0;
  std::int64_t t0 = 0;
  std::uint64_t alloc0 = 0;
  // Ends after `samples`, or 2 s after the stream stopped (samples superseded under load are
  // not waited for; n is printed).
  while (lat.size() < samples && mono_ns() < give_up && !(last_rx != 0 && mono_ns() - last_rx > 2'000'000'000)) {
    dds_waitset_wait(ws.get(), nullptr, 0, DDS_MSECS(100));
    for (std::size_t i = 0; i < cellguard::link::kOverrideReaderDepth; ++i) ptrs[i] = &buf[i];
    const int n = dds_take(rd.get(), ptrs, infos, cellguard::link::kOverrideReaderDepth,
                           cellguard::link::kOverrideReaderDepth);
    const std::int64_t rx = mono_ns();
    if (n > 0) last_rx = rx;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      if (warm < 200) {  // discovery and first-sample effects
        if (++warm == 200) {
          cpu0 = cpu_s();
          t0 = mono_ns();
          alloc0 = cellguard::rt::alloc::this_thread().allocations;
        }
        continue;
      }
      if (lat.size() < samples) lat.push_back(rx - buf[i].stamp_ns);
    }
  }
  const double cpu = cpu_s() - cpu0;
  const double wall = static_cast<double>(last_rx - t0) / 1e9;
  const double allocs = static_cast<double>(cellguard::rt::alloc::this_thread().allocations - alloc0);
  const Percentiles p = percentiles(lat);
  std::printf("result n=%zu p50_us=%.2f p99_us=%.2f max_us=%.2f cpu_pct=%.3f allocs_per_sample=%.3f\n", p.n, p.p50_us,
              p.p99_us, p.max_us, wall > 0 ? 100.0 * cpu / wall : 0.0,
              p.n > 0 ? allocs / static_cast<double>(p.n) : 0.0);
  std::fflush(stdout);
  return 0;
}

// ddsperf ping/pong at 1 kHz for `seconds`: per-second lines "50% Xus ... 99% Yus ... cnt N".
bool run_ddsperf(int seconds, double& p50_us, double& p99_us, std::size_t& count) {
  const std::string d = std::to_string(seconds + 2);
  std::vector<std::string> env = {std::string("CYCLONEDDS_URI=") + cellguard::test::loopback_dds_config()};
  cellguard::test::ChildProcess pong({"/usr/bin/ddsperf", "-D", d, "pong"}, env);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  cellguard::test::ChildProcess ping({"/usr/bin/ddsperf", "-D", std::to_string(seconds), "ping", "1000Hz"}, env);
  (void)ping.wait_exit(std::chrono::seconds(seconds + 10));
  std::vector<double> p50s;
  std::vector<double> p99s;
  count = 0;
  for (const auto& l : ping.lines()) {
    const auto a = l.text.find(" 50% ");
    const auto b = l.text.find(" 99% ");
    const auto c = l.text.find(" cnt ");
    if (a == std::string::npos || b == std::string::npos || c == std::string::npos) continue;
    p50s.push_back(std::atof(l.text.c_str() + a + 5));
    p99s.push_back(std::atof(l.text.c_str() + b + 5));
    count += static_cast<std::size_t>(std::atoll(l.text.c_str() + c + 5));
  }
  if (p50s.empty()) return false;
  std::sort(p50s.begin(), p50s.end());
  std::sort(p99s.begin(), p99s.end());
  p50_us = p50s[p50s.size() / 2];  // median of the per-second medians
  p99_us = p99s[p99s.size() / 2];  // median of the per-second 99th percentiles
  return true;
}

// One control tick's DDS mapping on the controller (the instruction budget "dds_mapping",
// toolchain/budgets.yaml): the tick's safety state and override to their wire types, and the
// robot state of that period validated from its wire type (a 6-link arm's capsules).
[[gnu::noinline]] std::uint64_t mapping_tick(const cellguard::core::TickOutputs& out,
                                             const cellguard::link::wire::RobotState& robot_wire,
                                             const cellguard::link::InputLimits& lim, cellguard::link::wire::SafetyState& ws,
                                             cellguard::link::wire::VelocityOverride& wo, cellguard::core::RobotState& robot) {
  cellguard::link::to_wire(out.state, ws);
  cellguard::link::to_wire(out.command, wo);
  return static_cast<std::uint64_t>(cellguard::link::from_wire(robot_wire, lim, robot)) + ws.seq + wo.seq;
}

int mapping_units(long n) {
  cellguard::core::RobotState r;
  r.stamp_ns = 1'000'000;
  r.seq = 1;
  r.tcp_pos_m = {0.5, 0.1, 0.4};
  r.tcp_vel_mps = {0.2, 0.05, 0.0};
  r.planned_vel_mps = {0.25, 0.0, 0.0};
  r.path_target_m = {0.6, 0.3, 0.4};
  r.capsule_count = 6;
  for (std::uint32_t k = 0; k < r.capsule_count; ++k) {
    const double z = 0.1 * static_cast<double>(k);
    r.capsules[k] = {{0.1, 0.0, z}, {0.1, 0.0, z + 0.1}, 0.06};
  }
  cellguard::link::wire::RobotState rw{};
  cellguard::link::to_wire(r, rw);
  const cellguard::link::InputLimits lim{};
  cellguard::link::wire::SafetyState ws{};
  cellguard::link::wire::VelocityOverride wo{};
  cellguard::core::RobotState back;
  std::uint64_t sink = 0;
  cellguard::core::TickOutputs out =
      cellguard::test::pattern_outputs(1, cellguard::core::OverrideCommand::kVelocity, 1'000'000);
  sink += mapping_tick(out, rw, lim, ws, wo, back);  // warm-up
  cellguard::bench::callgrind_start();
  for (long i = 0; i < n; ++i) {
    out.state.seq = out.command.seq = static_cast<std::uint64_t>(i) + 2;
    sink += mapping_tick(out, rw, lim, ws, wo, back);
  }
  cellguard::bench::callgrind_stop();
  std::printf("ran %ld mapping ticks (checksum %llu)\n", n, static_cast<unsigned long long>(sink));
  return 0;
}


/// One mode's figures, accumulated over the rounds.
struct ModeResult {
  std::string mode;
  std::vector<double> p50s, p99s, maxs;
  std::size_t n{0};
  double ctl_cpu_s{0};
  double ctl_wall_s{0};
  double robot_cpu_pct_sum{0};
  double robot_allocs_sum{0};
  double write_allocs{0};
  std::size_t writes{0};
  int rounds{0};
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// One round of one mode: robot side as a child, controller side here. False on failure.
bool run_mode(const std::string& self, const std::string& mode, const std::string& pki, int round, std::size_t samples,
              bool direct, bool listener, long poll_us, ModeResult& r) {
  const std::string config = write_config(mode, pki, round);
  auto loaded = cellguard::config::load_file(config);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    return false;
  }
  loaded.config->link.security.role = "controller";
  std::vector<std::string> robot_args = {self, "--role", "robot", "--config", config, "--samples", std::to_string(samples)};
  if (listener) robot_args.emplace_back("--listener");
  cellguard::test::ChildProcess robot(robot_args,
                                      {std::string("CYCLONEDDS_URI=") + cellguard::test::loopback_dds_config()});
  if (!robot.wait_line([](const std::string& l) { return l == "ready"; }, std::chrono::seconds(20))) return false;

  using Ring = cellguard::rt::SpscRing<cellguard::core::TickOutputs, 256>;
  auto ring = std::make_unique<Ring>();
  cellguard::link::RingSource<cellguard::core::TickOutputs, Ring> src(*ring);
  cellguard::link::Doorbell bell;
  cellguard::link::Participant part(loaded.config->link);
  cellguard::link::OutputPublisher::Sources s;
  s.outputs = &src;
  s.doorbell = poll_us > 0 ? nullptr : &bell;
  s.poll_ns = poll_us > 0 ? poll_us * 1000 : s.poll_ns;
  cellguard::link::OutputPublisher pub(part, s);
  if (!direct) pub.start();
  const std::int64_t match_deadline = mono_ns() + 30'000'000'000;
  while (pub.override_writer().matched_readers() == 0 && mono_ns() < match_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (pub.override_writer().matched_readers() == 0) {
    std::fprintf(stderr, "%s: the robot side never matched\n", mode.c_str());
    return false;
  }
  double cpu0 = 0.0;
  std::int64_t t0 = 0;
  std::thread loop([&] {
    std::int64_t next = mono_ns();
    for (std::uint64_t seq = 1; seq <= samples + 400; ++seq) {
      if (seq == 201) {  // the robot side's warm-up is over
        cpu0 = cpu_s();
        t0 = mono_ns();
      }
      next += 1'000'000;
      cellguard::test::sleep_until_ns(next);
      // The hand-off instant is the stamp the robot side subtracts.
      cellguard::core::TickOutputs out =
          cellguard::test::pattern_outputs(seq, cellguard::core::OverrideCommand::kFollowPath, mono_ns());
      if (direct) {
        pub.publish(out);  // breakdown only: DDS write on the loop thread (never in cellguard)
        continue;
      }
      (void)ring->try_push(out);  // a full ring counts the drop
      bell.ring();
    }
  });
  loop.join();
  r.ctl_cpu_s += cpu_s() - cpu0;
  r.ctl_wall_s += static_cast<double>(mono_ns() - t0) / 1e9;
  const auto res = robot.wait_line([](const std::string& l) { return l.rfind("result", 0) == 0; }, std::chrono::seconds(30));
  pub.stop();
  // Allocations per write on the writing thread: registered instance, matched reader, this mode's
  // protection (serialisation and, when secured, signing/encryption happen in dds_write).
  {
    constexpr std::uint64_t kWrites = 2000;
    cellguard::core::TickOutputs out =
        cellguard::test::pattern_outputs(samples + 1000, cellguard::core::OverrideCommand::kFollowPath, mono_ns());
    for (int i = 0; i < 100; ++i) {  // first writes may allocate (history, buffers)
      ++out.command.seq;
      pub.publish(out);
    }
    const std::uint64_t a0 = cellguard::rt::alloc::this_thread().allocations;
    for (std::uint64_t i = 0; i < kWrites; ++i) {
      ++out.command.seq;
      out.command.stamp_ns = mono_ns();
      pub.publish(out);
    }
    r.write_allocs += static_cast<double>(cellguard::rt::alloc::this_thread().allocations - a0);
    r.writes += kWrites;
  }
  if (!res) {
    std::fprintf(stderr, "%s: robot side produced no result\n", mode.c_str());
    return false;
  }
  std::size_t n = 0;
  double p50 = 0;
  double p99 = 0;
  double mx = 0;
  double rcpu = 0;
  double rall = 0;
  std::sscanf(res->text.c_str(), "result n=%zu p50_us=%lf p99_us=%lf max_us=%lf cpu_pct=%lf allocs_per_sample=%lf", &n,
              &p50, &p99, &mx, &rcpu, &rall);
  r.n += n;
  r.p50s.push_back(p50);
  r.p99s.push_back(p99);
  r.maxs.push_back(mx);
  r.robot_cpu_pct_sum += rcpu;
  r.robot_allocs_sum += rall;
  ++r.rounds;
  return true;
}

}  // namespace

static int bench_main(int argc, char** argv) {
  if (const long n = cellguard::bench::callgrind_units(argc, argv); n > 0) return mapping_units(n);
  std::size_t samples = 10'000;
  int rounds = 3;
  bool ddsperf = true;
  bool direct = false;
  bool listener = false;
  long poll_us = 0;
  std::string role;
  std::string config;
  std::string modes_arg = "plain,sign,encrypt";
  std::string pki;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--samples" && i + 1 < argc) samples = static_cast<std::size_t>(std::atoll(argv[++i]));
    if (a == "--rounds" && i + 1 < argc) rounds = std::max(1, std::atoi(argv[++i]));
    if (a == "--modes" && i + 1 < argc) modes_arg = argv[++i];
    if (a == "--pki" && i + 1 < argc) pki = std::filesystem::absolute(argv[++i]).string();  // the cells live in a temp dir
    if (a == "--json" && i + 1 < argc) json_path = argv[++i];
    if (a == "--no-ddsperf") ddsperf = false;
    if (a == "--direct") direct = true;
    if (a == "--listener") listener = true;
    if (a == "--poll-us" && i + 1 < argc) poll_us = std::atol(argv[++i]);
    if (a == "--role" && i + 1 < argc) role = argv[++i];
    if (a == "--config" && i + 1 < argc) config = argv[++i];
  }
  if (role == "robot") return run_robot(config, samples, listener);

  std::vector<std::string> modes;
  {
    std::stringstream ms(modes_arg);
    for (std::string m; std::getline(ms, m, ',');) {
      if (m != "plain" && m != "sign" && m != "encrypt") {
        std::fprintf(stderr, "--modes: plain, sign or encrypt, not '%s'\n", m.c_str());
        return 2;
      }
      modes.push_back(m);
    }
  }
  const auto tmp = std::filesystem::temp_directory_path() / ("cellguard-bench-link-" + std::to_string(getpid()));
  std::filesystem::create_directories(tmp);
  if (pki.empty()) {
    pki = (tmp / "pki").string();
    const std::string cmd = std::string(CELLGUARD_MAKE_PKI) + " " + pki + " --cell bench >/dev/null";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "cannot make the PKI (%s)\n", cmd.c_str());
      return 1;
    }
  }

  double dp50 = 0;
  double dp99 = 0;
  std::size_t dn = 0;
  const int seconds = static_cast<int>(samples / 1000) + 1;
  const bool have_ddsperf = ddsperf && run_ddsperf(seconds, dp50, dp99, dn);

  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) return 1;
  self[len] = '\0';
  std::vector<ModeResult> results(modes.size());
  for (std::size_t m = 0; m < modes.size(); ++m) results[m].mode = modes[m];
  const std::size_t per_round = std::max<std::size_t>(samples / static_cast<std::size_t>(rounds), 500);
  for (int round = 0; round < rounds; ++round) {
    for (std::size_t m = 0; m < modes.size(); ++m) {
      if (!run_mode(self, modes[m], pki, round, per_round, direct, listener, poll_us, results[m])) return 1;
    }
  }

  std::printf("override latency, loop hand-off -> robot-interface receipt (loopback, 1 kHz, %d rounds of %zu)%s\n", rounds,
              per_round,
              direct       ? " [--direct: written on the loop thread, publisher thread bypassed]"
              : poll_us > 0 ? " [publisher polling the ring]"
                            : " [publisher woken by the doorbell]");
  std::printf("  %-8s %7s %9s %9s %10s %9s %9s %10s %10s %12s %12s\n", "mode", "n", "p50 us", "p99 us", "max us",
              "p50/plain", "p99/plain", "ctl CPU %", "robot CPU %", "allocs/write", "allocs/take");
  const ModeResult* plain = nullptr;
  for (const auto& r : results) {
    if (r.mode == "plain") plain = &r;
  }
  std::string js = "{\n  \"rounds\": " + std::to_string(rounds) + ",\n  \"modes\": [";
  for (std::size_t m = 0; m < results.size(); ++m) {
    const ModeResult& r = results[m];
    const double p50 = median(r.p50s);
    const double p99 = median(r.p99s);
    const double mx = *std::max_element(r.maxs.begin(), r.maxs.end());
    const double rp50 = plain != nullptr ? p50 / median(plain->p50s) : 0.0;
    const double rp99 = plain != nullptr ? p99 / median(plain->p99s) : 0.0;
    const double ccpu = r.ctl_wall_s > 0 ? 100.0 * r.ctl_cpu_s / r.ctl_wall_s : 0.0;
    const double rcpu = r.robot_cpu_pct_sum / r.rounds;
    const double wal = r.writes > 0 ? r.write_allocs / static_cast<double>(r.writes) : 0.0;
    const double tal = r.robot_allocs_sum / r.rounds;
    std::printf("  %-8s %7zu %9.2f %9.2f %10.2f %8.2fx %8.2fx %10.2f %10.2f %12.3f %12.3f\n", r.mode.c_str(), r.n, p50, p99,
                mx, rp50, rp99, ccpu, rcpu, wal, tal);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%s\n    {\"mode\": \"%s\", \"n\": %zu, \"p50_us\": %.2f, \"p99_us\": %.2f, \"max_us\": %.2f, "
                  "\"p50_ratio\": %.3f, \"p99_ratio\": %.3f, \"controller_cpu_pct\": %.3f, \"robot_cpu_pct\": %.3f, "
                  "\"allocs_per_write\": %.3f, \"allocs_per_take\": %.3f}",
                  m == 0 ? "" : ",", r.mode.c_str(), r.n, p50, p99, mx, rp50, rp99, ccpu, rcpu, wal, tal);
    js += buf;
  }
  std::printf("  (p50/p99: median over the rounds of each round's percentile; CPU: %% of one core for the 1 kHz stream, "
              "controller side = this process, robot side = the receiving process; allocs: writing / taking thread)\n");
  if (have_ddsperf) {
    std::printf("  ddsperf plain (RTT/2): n=%zu  p50 %7.2f us  p99 %7.2f us  (median of per-second percentiles)\n", dn, dp50,
                dp99);
    if (plain != nullptr) {
      std::printf("  plain link vs ddsperf: p50 %.2fx  p99 %.2fx  (target <= 2x)\n", median(plain->p50s) / dp50,
                  median(plain->p99s) / dp99);
    }
  } else {
    std::printf("  ddsperf: not run\n");
  }
  for (const auto& r : results) {
    if (r.mode != "plain" && plain != nullptr) {
      const double ratio = median(r.p50s) / median(plain->p50s);
      std::printf("  target secured p50 <= 1.5x plain: %s %.2fx -> %s\n", r.mode.c_str(), ratio,
                  ratio <= 1.5 ? "met" : "MISSED");
    }
  }
  js += "\n  ]";
  if (have_ddsperf) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ",\n  \"ddsperf\": {\"n\": %zu, \"p50_us\": %.2f, \"p99_us\": %.2f}", dn, dp50, dp99);
    js += buf;
  }
  js += "\n}\n";
  if (!json_path.empty()) std::ofstream(json_path) << js;
  std::filesystem::remove_all(tmp);
  return 0;
}

int main(int argc, char** argv) {
  try {
    return bench_main(argc, argv);
  } catch (const std::exception& e) {  // e.g. credentials rejected: a clear error, not terminate()
    std::fprintf(stderr, "cellguard-bench-link: %s\n", e.what());
    return 1;
  }
}
