// `cellguard replay LOG`: re-runs core on a record log and checks that every output is
// reproduced bit for bit (SR-11). Exit codes:
//   0  identical (every recorded tick; with --allow-truncated also a log cut short)
//   1  an output differs: the first mismatching tick, field and values are printed
//   2  invalid arguments
//   3  the log has a gap (record ring overflow); verified up to the gap
//   4  the log is truncated (no end entry / an entry cut short)
//   5  the log is corrupt, incompatible with this build, or unreadable
#include <cinttypes>
#include <functional>
#include <memory>
#include <cstdio>
#include <string>

#include "cellguard/command.hpp"
#include "cellguard/rt/replay.hpp"

namespace cellguard::app {

namespace {

constexpr int kExitGap = 3;
constexpr int kExitTruncated = 4;
constexpr int kExitUnreadable = 5;

struct ReplayArgs {
  std::string log;
  bool allow_truncated{false};
  std::uint64_t max_ticks{0};
};

int run_replay(const ReplayArgs& a) {
  rt::replay::Options opt;
  opt.max_ticks = a.max_ticks;
  const rt::replay::Report r = rt::replay::replay_file(a.log, opt);
  using rt::replay::Outcome;
  switch (r.outcome) {
    case Outcome::kIdentical:
      std::printf("replay %s: identical: %s\n", a.log.c_str(), r.message.c_str());
      return kExitOk;
    case Outcome::kMismatch:
      std::printf("replay %s: MISMATCH at tick %" PRIu64 "\n", a.log.c_str(), r.tick);
      std::fprintf(stderr, "cellguard replay: %s\n", r.message.c_str());
      return kExitFailure;
    case Outcome::kGap:
      std::printf("replay %s: gap: %" PRIu64 " ticks verified identical\n", a.log.c_str(), r.ticks_verified);
      std::fprintf(stderr, "cellguard replay: %s\n", r.message.c_str());
      return kExitGap;
    case Outcome::kTruncated:
      if (a.allow_truncated && r.ticks_verified > 0) {
        std::printf("replay %s: identical up to the truncation: %" PRIu64 " ticks verified\n", a.log.c_str(),
                    r.ticks_verified);
        std::fprintf(stderr, "cellguard replay: warning: %s\n", r.message.c_str());
        return kExitOk;
      }
      std::printf("replay %s: truncated: %" PRIu64 " ticks verified identical\n", a.log.c_str(), r.ticks_verified);
      std::fprintf(stderr, "cellguard replay: %s\n", r.message.c_str());
      return kExitTruncated;
    case Outcome::kCorrupt:
    case Outcome::kIncompatible:
    case Outcome::kIoError:
      std::fprintf(stderr, "cellguard replay: %s: %s: %s\n", a.log.c_str(), rt::replay::to_string(r.outcome),
                   r.message.c_str());
      return kExitUnreadable;
  }
  return kExitUnreadable;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<ReplayArgs>();
  sub.add_option("log", args->log, "record log written by `cellguard run` (record.path)")->required();
  sub.add_flag("--allow-truncated", args->allow_truncated,
               "accept a log without its end entry (controller killed): exit 0 if every complete tick matches");
  sub.add_option("--max-ticks", args->max_ticks, "verify only the first N ticks (0 = all)");
  sub.footer(
      "Exit codes: 0 identical, 1 output mismatch (first tick printed), 2 bad arguments, 3 gap in the log, "
      "4 truncated log, 5 corrupt/incompatible/unreadable log.");
  return [args] { return run_replay(*args); };
}

const Registrar kReg{{"replay", "re-run core on a record log and verify every output bit for bit (SR-11)", &setup}};

}  // namespace

}  // namespace cellguard::app
