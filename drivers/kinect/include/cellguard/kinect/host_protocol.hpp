#pragma once
// Wire format between the Kinect driver and its libfreenect helper process
// (`cellguard-kinect-host`, README "Why a helper process"). The helper runs the libfreenect
// API (the real library or fakenect's build of it, chosen by path) and writes messages to a
// pipe on file descriptor 3; its stdout and stderr carry only libfreenect's own chatter.
// Same host, same compiler: fields are in host byte order, the header is a fixed 64 bytes.
#include <cstdint>
#include <type_traits>

namespace cellguard::kinect::host {

inline constexpr std::uint32_t kMagic = 0x484B4743U;  // "CGKH" read as little-endian
inline constexpr std::uint16_t kVersion = 1;
inline constexpr int kFrameFd = 3;                    ///< helper's message pipe
inline constexpr std::uint32_t kMaxTextBytes = 1024;  ///< hello / error text payload cap
inline constexpr std::uint32_t kMaxPayloadBytes = 640U * 480U * 2U;  ///< one 11-bit frame

enum class MessageType : std::uint16_t {
  kHello = 1,  ///< library opened and depth started; text: path of the library really loaded
  kFrame = 2,  ///< one depth frame; payload: width * height uint16 raw 11-bit values
  kEnd = 3,    ///< freenect_process_events() returned < 0 (fakenect: end of the dump)
  kError = 4,  ///< the helper could not start; text: why
};

/// Exit codes of the helper, so the driver can tell its failures apart.
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 2,
  kExitOrphan = 3,       ///< parent already gone at start
  kExitDlopen = 10,      ///< library missing or not a libfreenect
  kExitInit = 11,        ///< freenect_init failed
  kExitNoDevice = 12,    ///< no device at the index
  kExitOpen = 13,        ///< freenect_open_device failed
  kExitMode = 14,        ///< 11-bit medium depth mode not available / not accepted
  kExitStart = 15,       ///< freenect_start_depth failed
  kExitPipe = 16,        ///< the driver closed its end (normal when it stops us)
};

struct MessageHeader {
  std::uint32_t magic{kMagic};
  std::uint16_t version{kVersion};
  MessageType type{MessageType::kHello};
  std::uint64_t seq{0};             ///< frame counter of the helper, 1 for the first frame
  std::int64_t stamp_ns{0};         ///< CLOCK_MONOTONIC when libfreenect handed the frame over
  std::uint32_t device_timestamp{0};  ///< libfreenect's frame timestamp
  std::uint32_t width{0};
  std::uint32_t height{0};
  std::uint32_t payload_bytes{0};   ///< bytes following this header
  std::int32_t code{0};             ///< kEnd: process_events return; kError: exit code
  std::uint8_t reserved[20]{};
};
static_assert(sizeof(MessageHeader) == 64);
static_assert(std::is_trivially_copyable_v<MessageHeader>);

}  // namespace cellguard::kinect::host
