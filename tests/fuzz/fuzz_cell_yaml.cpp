// Fuzz target: the cell YAML loader (config::load_string), strict reader and every module's
// validate(). Property: a file yields either a configuration or errors, never both, every error
// names a key and a reason, and an accepted configuration passes every module's own checks.
#include "cellguard/config/config.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cellguard;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Relative calibration paths resolve in the source tree's config/ (its calibration files).
  const config::LoadResult r = config::load_string(text, "fuzz.yaml", CELLGUARD_FUZZ_CONFIG_DIR);
  CELLGUARD_FUZZ_CHECK(r.ok() == r.errors.empty());
  for (const auto& e : r.errors) {
    CELLGUARD_FUZZ_CHECK(!e.key.empty() && !e.reason.empty() && e.line >= 0 && e.column >= 0);
  }
  if (r.ok()) {
    const config::CellConfig& c = *r.config;
    CELLGUARD_FUZZ_CHECK(core::validate(c.supervisor).ok());
    CELLGUARD_FUZZ_CHECK(rt::validate(c.loop).ok());
    CELLGUARD_FUZZ_CHECK(link::validate(c.link).ok());
    CELLGUARD_FUZZ_CHECK(robot::validate(c.robot).ok());
    CELLGUARD_FUZZ_CHECK(!c.name.empty());
  }
  return 0;
}
