// Fuzz target: record logs (SR-11) as `cellguard replay` reads them (rt::replay::replay_bytes:
// header, entries, CRCs, then core re-run on the decoded inputs) and as the HIL judge reads them
// (hil::read_record_log). Property: every log ends in a defined outcome with a message when it
// is not identical; a log the replay calls identical was read to its End entry.
#include "cellguard/hil/record_log.hpp"
#include "cellguard/rt/replay.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cellguard;
  rt::replay::Options o;
  o.max_ticks = 5000;  // bounded work per input
  const rt::replay::Report r = rt::replay::replay_bytes(data, size, o);
  CELLGUARD_FUZZ_CHECK(static_cast<int>(r.outcome) <= static_cast<int>(rt::replay::Outcome::kIoError));
  CELLGUARD_FUZZ_CHECK(std::string(rt::replay::to_string(r.outcome)).size() > 0);
  if (r.outcome != rt::replay::Outcome::kIdentical) CELLGUARD_FUZZ_CHECK(!r.message.empty());
  if (r.outcome == rt::replay::Outcome::kIdentical && r.ticks_verified < o.max_ticks) CELLGUARD_FUZZ_CHECK(r.end_seen);
  CELLGUARD_FUZZ_CHECK(r.byte_offset <= size);
  const std::string path = fuzz::write_file("log.rec", data, size);
  const hil::RecordLogData d = hil::read_record_log(path);
  if (d.opened && !d.complete) CELLGUARD_FUZZ_CHECK(!d.message.empty());
  return 0;
}
