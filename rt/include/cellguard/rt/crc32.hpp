#pragma once
// CRC-32 (IEEE 802.3 polynomial, reflected, as used by zlib and PNG) for the record log's
// per-entry integrity check. Table driven, no allocation. RT-safe.
#include <cstddef>
#include <cstdint>

namespace cellguard::rt {

/// Continues a CRC over more bytes: crc32(b, crc32(a)) == crc32(a ++ b). Start with 0.
[[nodiscard]] std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0) noexcept;

}  // namespace cellguard::rt
