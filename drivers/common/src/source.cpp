#include "cellguard/driver_common/source.hpp"

#include <cstdarg>
#include <cstdio>

namespace cellguard::driver_common {

void SourceError::set_error(const char* fmt, ...) noexcept {
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(error_, sizeof error_, fmt, ap);
  va_end(ap);
}

bool SourceError::fail_open(const char* key) noexcept {
  char text[sizeof error_];
  std::snprintf(text, sizeof text, "%s", error_);
  set_error("%s: %s", key, text);
  return false;
}

}  // namespace cellguard::driver_common
