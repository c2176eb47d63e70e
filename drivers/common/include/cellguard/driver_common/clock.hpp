#pragma once
// Kept so code written against the old name still builds: the one clock helper is
// cellguard/rt/clock.hpp (rt::monotonic_now_ns, rt::sleep_until_ns). Include that instead.
#include "cellguard/rt/clock.hpp"

namespace cellguard::driver_common {

using rt::monotonic_now_ns;
using rt::sleep_until_ns;

}  // namespace cellguard::driver_common
