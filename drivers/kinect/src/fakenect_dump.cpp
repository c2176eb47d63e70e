#include "cellguard/kinect/fakenect_dump.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cellguard/kinect/depth_model.hpp"

namespace cellguard::kinect {

namespace {

constexpr std::size_t kMaxIndexBytes = 64U * 1024U * 1024U;
constexpr std::size_t kMaxHeaderBytes = 64;  // "P5 640 480 65535\n" is 17

std::string errno_text() { return std::strerror(errno); }

std::string line_ref(std::size_t line_no, const std::string& name) {
  return "INDEX.txt line " + std::to_string(line_no) + " (" + name + ")";
}

// Reads a whole (small) file; false with a message on failure.
bool read_file(const std::string& path, std::size_t max_bytes, std::string& out, std::string& error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = "cannot open " + path + ": " + errno_text();
    return false;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    error = path + " is not a regular file";
    return false;
  }
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    ::close(fd);
    error = path + " is larger than " + std::to_string(max_bytes) + " bytes";
    return false;
  }
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t r = ::read(fd, out.data() + got, out.size() - got);
    if (r < 0 && errno == EINTR) {
      continue;
    }
    if (r <= 0) {
      ::close(fd);
      error = "cannot read " + path + (r < 0 ? ": " + errno_text() : ": file shrank");
      return false;
    }
    got += static_cast<std::size_t>(r);
  }
  ::close(fd);
  return true;
}

// Parses fakenect's "%c-%lf-%u-" prefix strictly: type, '-', a decimal time, '-', an unsigned
// decimal timestamp, then '.' or '-' (what the recorder writes after the timestamp).
bool parse_name(const std::string& name, FakenectEntry& e) {
  if (name.size() < 5 || name[1] != '-') {
    return false;
  }
  e.type = name[0];
  const char* p = name.c_str() + 2;
  char* end = nullptr;
  errno = 0;
  const double t = std::strtod(p, &end);
  if (end == p || errno != 0 || *end != '-' || !std::isfinite(t) || t < 0.0) {
    return false;
  }
  p = end + 1;
  if (*p < '0' || *p > '9') {
    return false;
  }
  errno = 0;
  const unsigned long long ts = std::strtoull(p, &end, 10);
  if (end == p || errno != 0 || ts > 0xFFFFFFFFULL || (*end != '.' && *end != '-')) {
    return false;
  }
  e.time_s = t;
  e.timestamp = static_cast<std::uint32_t>(ts);
  e.file = name;
  return true;
}

bool plain_name(const std::string& name) {
  if (name.empty() || name == "." || name == "..") {
    return false;
  }
  for (const char c : name) {
    if (c == '/' || static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
      return false;
    }
  }
  return true;
}

// Checks one depth PGM: header line, dimensions, maxval, exact payload size.
bool check_depth_pgm(const std::string& path, std::string& why) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    why = std::string("cannot open: ") + errno_text();
    return false;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    why = "not a regular file";
    return false;
  }
  char head[kMaxHeaderBytes + 1] = {};
  ssize_t n = 0;
  do {
    n = ::read(fd, head, kMaxHeaderBytes);
  } while (n < 0 && errno == EINTR);
  ::close(fd);
  if (n <= 0) {
    why = "empty file";
    return false;
  }
  head[n] = '\0';
  const char* nl = static_cast<const char*>(std::memchr(head, '\n', static_cast<std::size_t>(n)));
  if (nl == nullptr) {
    why = "no one-line PGM header (fakenect needs \"P5 640 480 <maxval>\\n\")";
    return false;
  }
  const std::string line(head, static_cast<std::size_t>(nl - head));
  unsigned w = 0;
  unsigned h = 0;
  unsigned maxval = 0;
  char magic[3] = {};
  int used = 0;
  if (std::sscanf(line.c_str(), "%2s %u %u %u%n", magic, &w, &h, &maxval, &used) != 4 ||
      static_cast<std::size_t>(used) != line.size() || std::strcmp(magic, "P5") != 0) {
    why = "header \"" + line + "\" is not \"P5 <w> <h> <maxval>\" on one line";
    return false;
  }
  if (w != kDepthWidth || h != kDepthHeight) {
    why = "frame is " + std::to_string(w) + "x" + std::to_string(h) + ", fakenect plays 640x480 only";
    return false;
  }
  if (maxval < kRawNoDepth || maxval > 65535) {
    why = "maxval " + std::to_string(maxval) + " cannot hold 11-bit depth (2047..65535)";
    return false;
  }
  const std::size_t header_bytes = line.size() + 1;
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size != header_bytes + kDepthFrameBytes) {
    why = "payload is " + std::to_string(size - header_bytes) + " bytes, expected " +
          std::to_string(kDepthFrameBytes) + (size < header_bytes + kDepthFrameBytes ? " (truncated)" : "");
    return false;
  }
  return true;
}

bool write_file(const std::string& path, const void* a, std::size_t na, const void* b, std::size_t nb,
                std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = "cannot create " + path + ": " + errno_text();
    return false;
  }
  const void* parts[2] = {a, b};
  const std::size_t sizes[2] = {na, nb};
  for (int i = 0; i < 2; ++i) {
    const auto* p = static_cast<const unsigned char*>(parts[i]);
    std::size_t left = sizes[i];
    while (left > 0) {
      const ssize_t w = ::write(fd, p, left);
      if (w < 0 && errno == EINTR) {
        continue;
      }
      if (w <= 0) {
        error = "cannot write " + path + ": " + errno_text();
        ::close(fd);
        return false;
      }
      p += w;
      left -= static_cast<std::size_t>(w);
    }
  }
  if (::close(fd) != 0) {
    error = "cannot write " + path + ": " + errno_text();
    return false;
  }
  return true;
}

bool make_dirs(const std::string& dir, std::string& error) {
  std::string partial;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = dir.find('/', pos + 1);
    partial = dir.substr(0, pos);
    if (partial.empty()) {
      continue;
    }
    if (::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
      error = "cannot create folder " + partial + ": " + errno_text();
      return false;
    }
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    error = dir + " is not a folder";
    return false;
  }
  return true;
}

}  // namespace

bool validate_dump(const std::string& dir, const DumpCheckOptions& options, FakenectIndex& index,
                   std::string& error) {
  index.entries.clear();
  index.depth.clear();
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    error = "fakenect dump " + dir + " is not a folder";
    return false;
  }
  std::string text;
  if (!read_file(dir + "/INDEX.txt", kMaxIndexBytes, text, error)) {
    error = "fakenect dump " + dir + ": " + error;
    return false;
  }
  std::size_t line_no = 0;
  std::size_t pos = 0;
  bool ended = false;  // an empty line ends fakenect's playback
  double prev_t = -1.0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t stop = nl == std::string::npos ? text.size() : nl;
    const std::string name = text.substr(pos, stop - pos);
    pos = stop + 1;
    ++line_no;
    if (name.empty()) {
      ended = true;
      continue;
    }
    if (ended) {
      error = "INDEX.txt line " + std::to_string(line_no) +
              ": entries after an empty line (fakenect stops playback at the empty line)";
      return false;
    }
    if (!plain_name(name)) {
      error = "INDEX.txt line " + std::to_string(line_no) +
              ": not a plain file name (path separator or control character)";
      return false;
    }
    FakenectEntry e;
    if (!parse_name(name, e) || (e.type != 'd' && e.type != 'r' && e.type != 'a')) {
      error = line_ref(line_no, name) + ": not a fakenect name <d|r|a>-<time>-<timestamp>.<ext>";
      return false;
    }
    if (prev_t >= 0.0) {
      if (e.time_s < prev_t) {
        error = line_ref(line_no, name) + ": time goes backwards";
        return false;
      }
      if ((e.time_s - prev_t) * 1e9 > static_cast<double>(options.max_gap_ns)) {
        error = line_ref(line_no, name) + ": time step of " + std::to_string(e.time_s - prev_t) +
                " s exceeds the limit (fakenect would sleep that long)";
        return false;
      }
    }
    prev_t = e.time_s;
    const std::string path = dir + "/" + name;
    struct stat fs {};
    if (::stat(path.c_str(), &fs) != 0) {
      error = line_ref(line_no, name) + ": file missing";
      return false;
    }
    if (!S_ISREG(fs.st_mode)) {
      error = line_ref(line_no, name) + ": not a regular file";
      return false;
    }
    if (e.type == 'd') {
      std::string why;
      if (!check_depth_pgm(path, why)) {
        error = line_ref(line_no, name) + ": " + why;
        return false;
      }
      index.depth.push_back(index.entries.size());
    }
    index.entries.push_back(e);
    if (index.entries.size() > options.max_entries) {
      error = "INDEX.txt has more than " + std::to_string(options.max_entries) + " entries";
      return false;
    }
  }
  if (index.depth.empty()) {
    error = "fakenect dump " + dir + " holds no depth frame";
    return false;
  }
  return true;
}

std::string depth_file_name(double time_s, std::uint32_t timestamp) {
  char name[96];
  std::snprintf(name, sizeof name, "d-%f-%u.pgm", time_s, timestamp);
  return name;
}

bool FakenectWriter::open(const std::string& dir, bool overwrite, std::string& error) {
  open_ = false;
  names_.clear();
  if (dir.empty()) {
    error = "empty output folder";
    return false;
  }
  if (!make_dirs(dir, error)) {
    return false;
  }
  const std::string index = dir + "/INDEX.txt";
  struct stat st {};
  if (::stat(index.c_str(), &st) == 0) {
    if (!overwrite) {
      error = index + " already exists (pass --overwrite to replace the dump)";
      return false;
    }
    if (::unlink(index.c_str()) != 0) {
      error = "cannot remove " + index + ": " + errno_text();
      return false;
    }
  }
  dir_ = dir;
  open_ = true;
  return true;
}

bool FakenectWriter::add_depth(double time_s, std::uint32_t timestamp, const std::uint16_t* raw,
                               std::string& error) {
  if (!open_) {
    error = "writer not open";
    return false;
  }
  if (!std::isfinite(time_s) || time_s < 0.0) {
    error = "frame time must be finite and >= 0";
    return false;
  }
  const std::string name = depth_file_name(time_s, timestamp);
  char header[32];
  const int n = std::snprintf(header, sizeof header, "P5 %u %u 65535\n", kDepthWidth, kDepthHeight);
  // The recorder writes the buffer as it sits in memory; so do we (host order, README).
  if (!write_file(dir_ + "/" + name, header, static_cast<std::size_t>(n), raw, kDepthFrameBytes, error)) {
    return false;
  }
  names_.push_back(name);
  return true;
}

bool FakenectWriter::finish(std::string& error) {
  if (!open_) {
    error = "writer not open";
    return false;
  }
  std::string text;
  for (const auto& n : names_) {
    text += n;
    text += '\n';
  }
  if (!write_file(dir_ + "/INDEX.txt", text.data(), text.size(), nullptr, 0, error)) {
    return false;
  }
  open_ = false;
  return true;
}

bool read_mm_frame(const std::string& path, std::uint16_t* mm, std::string& error) {
  std::string bytes;
  if (!read_file(path, kDepthFrameBytes + 1, bytes, error)) {
    return false;
  }
  if (bytes.size() != kDepthFrameBytes) {
    error = path + " is " + std::to_string(bytes.size()) + " bytes, expected " + std::to_string(kDepthFrameBytes) +
            " (640x480 uint16 millimetres)";
    return false;
  }
  // Little-endian on disk, whatever the host.
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  for (std::size_t i = 0; i < kDepthPixels; ++i) {
    mm[i] = static_cast<std::uint16_t>(b[2 * i] | (b[2 * i + 1] << 8U));
  }
  return true;
}

bool convert_mm_to_fakenect(const std::string& src, const std::string& out_dir, const MmToFakenectOptions& options,
                            MmToFakenectReport& report, std::string& error) {
  report = MmToFakenectReport{};
  DepthModel model;
  const core::Status st = model.init(options.depth_model);
  if (!st.ok()) {
    error = std::string("depth model: ") + st.field + ": " + st.reason;
    return false;
  }
  if (!std::isfinite(options.fps) || options.fps <= 0.0 || options.fps > 1000.0) {
    error = "fps must be in (0, 1000]";
    return false;
  }
  if (!std::isfinite(options.start_time_s) || options.start_time_s < 0.0) {
    error = "start time must be finite and >= 0";
    return false;
  }
  struct stat st_src {};
  if (::stat(src.c_str(), &st_src) != 0) {
    error = "source " + src + " not found";
    return false;
  }
  std::vector<std::string> files;
  if (S_ISREG(st_src.st_mode)) {
    files.push_back(src);
  } else if (S_ISDIR(st_src.st_mode)) {
    DIR* d = ::opendir(src.c_str());
    if (d == nullptr) {
      error = "cannot list " + src + ": " + errno_text();
      return false;
    }
    std::vector<std::string> names;
    while (const dirent* e = ::readdir(d)) {
      if (e->d_name[0] == '.') {
        continue;
      }
      const std::string path = src + "/" + e->d_name;
      struct stat fs {};
      if (::stat(path.c_str(), &fs) == 0 && S_ISREG(fs.st_mode)) {
        names.emplace_back(e->d_name);
      }
    }
    ::closedir(d);
    std::sort(names.begin(), names.end());  // byte-wise: "file-name order"
    for (const auto& n : names) {
      files.push_back(src + "/" + n);
    }
  } else {
    error = "source " + src + " is neither a file nor a folder";
    return false;
  }
  if (files.empty()) {
    error = "source folder " + src + " holds no frame files";
    return false;
  }
  // Check every input before writing anything: a bad file leaves no half-written dump.
  std::vector<std::uint16_t> mm(kDepthPixels);
  for (const auto& f : files) {
    if (!read_mm_frame(f, mm.data(), error)) {
      return false;
    }
  }
  FakenectWriter writer;
  if (!writer.open(out_dir, options.overwrite, error)) {
    return false;
  }
  std::vector<std::uint16_t> raw(kDepthPixels);
  for (std::size_t k = 0; k < files.size(); ++k) {
    if (!read_mm_frame(files[k], mm.data(), error)) {
      return false;
    }
    for (std::size_t i = 0; i < kDepthPixels; ++i) {
      const std::uint16_t r = model.mm_to_raw(mm[i]);
      raw[i] = r;
      if (mm[i] != 0) {
        if (r == kRawNoDepth) {
          ++report.unrepresentable;
        } else {
          ++report.valid_pixels;
        }
      }
    }
    const double t = options.start_time_s + static_cast<double>(k) / options.fps;
    if (!writer.add_depth(t, static_cast<std::uint32_t>(k + 1), raw.data(), error)) {
      return false;
    }
    report.sources.push_back(files[k]);
  }
  if (!writer.finish(error)) {
    return false;
  }
  report.frames = files.size();
  return true;
}

}  // namespace cellguard::kinect
