// Fuzz target: fakenect dumps (kinect::validate_dump: INDEX.txt lines, file names, times, PGM
// depth headers and sizes) and the raw millimetre frames of `cellguard convert mm-to-fakenect`
// (kinect::read_mm_frame). Input: INDEX.txt text, a NUL, one flag byte, then the content every
// file named in the index gets (at most 8 names, plain names only). Flag bit 0 pads the content
// with zeros to a full 640x480x2 frame after its header line, so small inputs reach valid
// frames. Property: an accepted dump has a depth frame whose entry exists and is type 'd'.
#include <cstring>
#include <vector>

#include "cellguard/kinect/fakenect_dump.hpp"
#include "fuzz_target.hpp"

namespace {
constexpr std::size_t kFrameBytes = 640U * 480U * 2U;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  using namespace cellguard;
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t index_len = nul == nullptr ? size : static_cast<std::size_t>(nul - data);
  const std::string index(reinterpret_cast<const char*>(data), index_len);
  const std::uint8_t flag = nul != nullptr && index_len + 1 < size ? data[index_len + 1] : 0;
  const std::size_t body_at = nul != nullptr ? std::min(size, index_len + 2) : size;
  std::vector<std::uint8_t> body(data + body_at, data + size);
  if ((flag & 1U) != 0) {
    const auto nl = std::find(body.begin(), body.end(), '\n');
    const std::size_t head = nl == body.end() ? body.size() : static_cast<std::size_t>(nl - body.begin()) + 1;
    body.resize(head + kFrameBytes, 0);  // header line + exactly one frame (cuts or pads)
  }

  const fs::path dir = fuzz::scratch() / "dump";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  {
    std::ofstream(dir / "INDEX.txt", std::ios::binary) << index;
  }
  std::size_t files = 0;
  std::size_t start = 0;
  while (start < index.size() && files < 8) {
    std::size_t end = index.find('\n', start);
    if (end == std::string::npos) end = index.size();
    const std::string name = index.substr(start, end - start);
    start = end + 1;
    if (name.empty() || name.size() > 128 || name == "." || name == ".." || name == "INDEX.txt" ||
        name.find('/') != std::string::npos || name.find('\0') != std::string::npos) {
      continue;
    }
    std::ofstream f(dir / name, std::ios::binary);
    f.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
    ++files;
  }
  kinect::FakenectIndex idx;
  std::string error;
  kinect::DumpCheckOptions opt;
  opt.max_entries = 64;
  if (kinect::validate_dump(dir.string(), opt, idx, error)) {
    CELLGUARD_FUZZ_CHECK(!idx.depth.empty());
    for (const std::size_t k : idx.depth) {
      CELLGUARD_FUZZ_CHECK(k < idx.entries.size());
      CELLGUARD_FUZZ_CHECK(idx.entries[k].type == 'd');
    }
  } else {
    CELLGUARD_FUZZ_CHECK(!error.empty());
  }
  // The same bytes as a raw millimetre frame.
  const std::string mm_path = fuzz::write_file("frame.raw", body.data(), body.size());
  static std::vector<std::uint16_t> mm(640U * 480U);
  std::string mm_error;
  if (!kinect::read_mm_frame(mm_path, mm.data(), mm_error)) CELLGUARD_FUZZ_CHECK(!mm_error.empty());
  return 0;
}
