// Fuzz target: HIL scenario files (hil::parse_scenario_string). Property: a scenario or errors,
// never both; every error has a reason.
#include "cellguard/hil/scenario.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const cellguard::hil::ScenarioResult r = cellguard::hil::parse_scenario_string(text, "fuzz.yaml");
  CELLGUARD_FUZZ_CHECK(r.ok() == r.errors.empty());
  for (const auto& e : r.errors) CELLGUARD_FUZZ_CHECK(!e.format().empty());
  return 0;
}
