// cellguard-kinect-host: runs the libfreenect API in a process of its own and streams 11-bit
// depth frames to the Kinect driver over a pipe (fd 3, host_protocol.hpp).
//
// Why a separate process (README "Why a helper process"): fakenect's build of libfreenect
// calls exit(1) on a missing file, prints to stdout (which would corrupt `cellguard detect`'s
// JSON lines), keeps its playback state in globals (one dump per process) and can sleep for as
// long as the recording's time stamps say; a real device's libusb stack can hang in a read.
// In a child all of that costs the driver a restart, never its own process.
//
// The library is chosen by path (--lib) and dlopen()ed, so the same code runs the real device
// (libfreenect.so.0.5) and fakenect (fakenect/libfreenect.so.0.5) without LD_LIBRARY_PATH games,
// and the hello message reports which file was really loaded.
//
// Usage: cellguard-kinect-host --lib PATH [--device N] [--parent-pid PID]
//   fakenect reads its dump folder from the environment variable FAKENECT_PATH.
#include <dlfcn.h>
#include <libfreenect.h>
#include <signal.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cellguard/kinect/host_protocol.hpp"
#include "cellguard/rt/clock.hpp"

namespace {

using cellguard::kinect::host::MessageHeader;
using cellguard::kinect::host::MessageType;
namespace hp = cellguard::kinect::host;

// libfreenect entry points, resolved from the chosen library.
struct Api {
  int (*init)(freenect_context**, freenect_usb_context*) = nullptr;
  int (*shutdown)(freenect_context*) = nullptr;
  void (*set_log_level)(freenect_context*, freenect_loglevel) = nullptr;
  void (*select_subdevices)(freenect_context*, freenect_device_flags) = nullptr;
  int (*num_devices)(freenect_context*) = nullptr;
  int (*open_device)(freenect_context*, freenect_device**, int) = nullptr;
  int (*close_device)(freenect_device*) = nullptr;
  freenect_frame_mode (*find_depth_mode)(freenect_resolution, freenect_depth_format) = nullptr;
  int (*set_depth_mode)(freenect_device*, freenect_frame_mode) = nullptr;
  void (*set_depth_callback)(freenect_device*, freenect_depth_cb) = nullptr;
  int (*start_depth)(freenect_device*) = nullptr;
  int (*stop_depth)(freenect_device*) = nullptr;
  int (*process_events)(freenect_context*) = nullptr;
};

Api g_api;
std::uint64_t g_seq = 0;
bool g_pipe_broken = false;
freenect_frame_mode g_mode{};

// Writes all bytes to the message pipe; false when the driver has gone.
bool write_all(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(hp::kFrameFd, p, n);
    if (w < 0) {
      if (errno == EINTR) {
        continue;
      }
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool send(MessageType type, std::int32_t code, const void* payload, std::uint32_t bytes) {
  MessageHeader h{};
  h.type = type;
  h.code = code;
  h.payload_bytes = bytes;
  h.stamp_ns = cellguard::rt::monotonic_now_ns();
  return write_all(&h, sizeof h) && (bytes == 0 || write_all(payload, bytes));
}

bool send_text(MessageType type, std::int32_t code, const char* text) {
  std::size_t n = std::strlen(text);
  if (n > hp::kMaxTextBytes) {
    n = hp::kMaxTextBytes;
  }
  return send(type, code, text, static_cast<std::uint32_t>(n));
}

[[noreturn]] void fail(int exit_code, const char* what) {
  char text[hp::kMaxTextBytes];
  std::snprintf(text, sizeof text, "%s", what);
  send_text(MessageType::kError, exit_code, text);
  std::fprintf(stderr, "cellguard-kinect-host: %s\n", text);
  std::_Exit(exit_code);
}

void on_depth(freenect_device* /*dev*/, void* depth, std::uint32_t timestamp) {
  if (g_pipe_broken) {
    return;
  }
  MessageHeader h{};
  h.type = MessageType::kFrame;
  h.seq = ++g_seq;
  h.stamp_ns = cellguard::rt::monotonic_now_ns();
  h.device_timestamp = timestamp;
  h.width = static_cast<std::uint32_t>(g_mode.width);
  h.height = static_cast<std::uint32_t>(g_mode.height);
  h.payload_bytes = static_cast<std::uint32_t>(g_mode.bytes);
  if (!write_all(&h, sizeof h) || !write_all(depth, h.payload_bytes)) {
    g_pipe_broken = true;
  }
}

template <class F>
void resolve(void* lib, const char* name, F& fn, bool required) {
  void* sym = dlsym(lib, name);
  if (sym == nullptr && required) {
    char text[512];
    std::snprintf(text, sizeof text, "library lacks %s: not a libfreenect", name);
    fail(hp::kExitDlopen, text);
  }
  // POSIX guarantees object and function pointers convert (dlsym's contract).
  fn = reinterpret_cast<F>(sym);
}

}  // namespace

int main(int argc, char** argv) {
  const char* lib_path = nullptr;
  int device_index = 0;
  long parent_pid = 0;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--lib") == 0 && has_value) {
      lib_path = argv[++i];
    } else if (std::strcmp(argv[i], "--device") == 0 && has_value) {
      device_index = static_cast<int>(std::strtol(argv[++i], nullptr, 10));
    } else if (std::strcmp(argv[i], "--parent-pid") == 0 && has_value) {
      parent_pid = std::strtol(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: cellguard-kinect-host --lib PATH [--device N] [--parent-pid PID]\n");
      return hp::kExitUsage;
    }
  }
  if (lib_path == nullptr) {
    std::fprintf(stderr, "cellguard-kinect-host: --lib is required\n");
    return hp::kExitUsage;
  }
  // Die with the driver: no orphan keeps a Kinect claimed. The check after prctl closes the
  // race with a parent that died before the call.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (parent_pid != 0 && getppid() != parent_pid) {
    return hp::kExitOrphan;
  }
  signal(SIGPIPE, SIG_IGN);

  void* lib = dlopen(lib_path, RTLD_NOW | RTLD_LOCAL);
  if (lib == nullptr) {
    char text[hp::kMaxTextBytes];
    std::snprintf(text, sizeof text, "cannot load %s: %s", lib_path, dlerror());
    fail(hp::kExitDlopen, text);
  }
  resolve(lib, "freenect_init", g_api.init, true);
  resolve(lib, "freenect_shutdown", g_api.shutdown, true);
  resolve(lib, "freenect_set_log_level", g_api.set_log_level, false);
  resolve(lib, "freenect_select_subdevices", g_api.select_subdevices, false);
  resolve(lib, "freenect_num_devices", g_api.num_devices, true);
  resolve(lib, "freenect_open_device", g_api.open_device, true);
  resolve(lib, "freenect_close_device", g_api.close_device, true);
  resolve(lib, "freenect_find_depth_mode", g_api.find_depth_mode, true);
  resolve(lib, "freenect_set_depth_mode", g_api.set_depth_mode, true);
  resolve(lib, "freenect_set_depth_callback", g_api.set_depth_callback, true);
  resolve(lib, "freenect_start_depth", g_api.start_depth, true);
  resolve(lib, "freenect_stop_depth", g_api.stop_depth, true);
  resolve(lib, "freenect_process_events", g_api.process_events, true);

  char loaded[PATH_MAX] = "?";
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(g_api.init), &info) != 0 && info.dli_fname != nullptr) {
    if (realpath(info.dli_fname, loaded) == nullptr) {
      std::snprintf(loaded, sizeof loaded, "%s", info.dli_fname);
    }
  }

  freenect_context* ctx = nullptr;
  if (g_api.init(&ctx, nullptr) < 0 || ctx == nullptr) {
    fail(hp::kExitInit, "freenect_init failed (USB access? permissions?)");
  }
  if (g_api.set_log_level != nullptr) {
    g_api.set_log_level(ctx, FREENECT_LOG_WARNING);
  }
  if (g_api.select_subdevices != nullptr) {
    g_api.select_subdevices(ctx, FREENECT_DEVICE_CAMERA);  // depth only: leave motor and audio
  }
  const int n = g_api.num_devices(ctx);
  if (n <= device_index) {
    char text[256];
    std::snprintf(text, sizeof text, "no Kinect at index %d (%d found)", device_index, n < 0 ? 0 : n);
    fail(hp::kExitNoDevice, text);
  }
  freenect_device* dev = nullptr;
  if (g_api.open_device(ctx, &dev, device_index) < 0 || dev == nullptr) {
    fail(hp::kExitOpen, "freenect_open_device failed");
  }
  g_mode = g_api.find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT);
  if (g_mode.is_valid == 0 || g_mode.width != 640 || g_mode.height != 480 ||
      g_mode.bytes != 640 * 480 * 2) {
    fail(hp::kExitMode, "FREENECT_DEPTH_11BIT 640x480 mode not offered");
  }
  if (g_api.set_depth_mode(dev, g_mode) < 0) {
    fail(hp::kExitMode, "freenect_set_depth_mode(11-bit, 640x480) failed");
  }
  g_api.set_depth_callback(dev, &on_depth);
  if (g_api.start_depth(dev) < 0) {
    fail(hp::kExitStart, "freenect_start_depth failed");
  }
  if (!send_text(MessageType::kHello, 0, loaded)) {
    std::_Exit(hp::kExitPipe);
  }

  int rc = 0;
  while (!g_pipe_broken) {
    rc = g_api.process_events(ctx);
    if (rc < 0) {
      break;
    }
  }
  if (g_pipe_broken) {
    std::_Exit(hp::kExitPipe);  // the driver stopped us; skip libusb teardown
  }
  send(MessageType::kEnd, rc, nullptr, 0);
  g_api.stop_depth(dev);
  g_api.close_device(dev);
  g_api.shutdown(ctx);
  std::fflush(stdout);
  return hp::kExitOk;
}
