#pragma once
// A UDP probe across the lab, the oracle for the impairments: a sender thread in one host's
// namespace sends numbered datagrams stamped with CLOCK_MONOTONIC, a receiver thread in another
// records when each arrives. The hosts share this machine's clock, so the one-way delay of every
// datagram is known exactly, as are losses, duplicates and reordering.
#include <fcntl.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

namespace cellguard::net {

inline std::int64_t probe_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct ProbeArrival {
  std::uint32_t seq;
  std::int64_t sent_ns;
  std::int64_t recv_ns;
};

struct ProbeResult {
  std::size_t sent{0};
  std::vector<ProbeArrival> arrivals;  ///< in arrival order, duplicates included
  std::string error;

  [[nodiscard]] std::size_t unique() const {
    std::vector<bool> seen(sent, false);
    std::size_t n = 0;
    for (const auto& a : arrivals) {
      if (a.seq < sent && !seen[a.seq]) {
        seen[a.seq] = true;
        ++n;
      }
    }
    return n;
  }
  [[nodiscard]] std::size_t duplicates() const { return arrivals.size() - unique(); }
  /// Arrivals whose sequence number is below one that arrived before them (duplicates excluded).
  [[nodiscard]] std::size_t reordered() const {
    std::vector<bool> seen(sent, false);
    std::uint32_t highest = 0;
    bool any = false;
    std::size_t n = 0;
    for (const auto& a : arrivals) {
      if (a.seq >= sent || seen[a.seq]) continue;
      seen[a.seq] = true;
      if (any && a.seq < highest) ++n;
      if (!any || a.seq > highest) highest = a.seq;
      any = true;
    }
    return n;
  }
  /// One-way delays of first arrivals, ms.
  [[nodiscard]] std::vector<double> delays_ms() const {
    std::vector<bool> seen(sent, false);
    std::vector<double> d;
    for (const auto& a : arrivals) {
      if (a.seq >= sent || seen[a.seq]) continue;
      seen[a.seq] = true;
      d.push_back(static_cast<double>(a.recv_ns - a.sent_ns) * 1e-6);
    }
    return d;
  }
};

namespace detail {
inline bool enter(const std::string& netns_path, std::string& error) {
  const int fd = open(netns_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || setns(fd, CLONE_NEWNET) != 0) {
    error = "setns " + netns_path + ": " + std::strerror(errno);
    if (fd >= 0) close(fd);
    return false;
  }
  close(fd);
  return true;
}
}  // namespace detail

/// Sends `count` datagrams at `rate_hz` from the host at from_ns (a namespace path) to
/// to_address:port, received in the host at to_ns; waits linger_ms after the last for late ones.
inline ProbeResult udp_probe(const std::string& from_ns, const std::string& to_ns, const std::string& to_address,
                             int port, std::size_t count, double rate_hz, int linger_ms = 300) {
  ProbeResult r;
  r.sent = count;
  std::atomic<bool> receiver_ready{false};
  std::atomic<bool> sender_done{false};
  std::string rx_error;
  std::string tx_error;
  std::thread rx([&] {
    // setns changes this thread's namespace only; the socket belongs to the receiving host.
    if (!detail::enter(to_ns, rx_error)) {
      receiver_ready = true;
      return;
    }
    const int s = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    const int big = 8 << 20;
    setsockopt(s, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    if (s < 0 || bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      rx_error = std::string("bind: ") + std::strerror(errno);
      receiver_ready = true;
      if (s >= 0) close(s);
      return;
    }
    timeval tv{0, 20'000};
    setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    receiver_ready = true;
    std::int64_t quiet_since = 0;
    unsigned char buf[64];
    for (;;) {
      const ssize_t n = recv(s, buf, sizeof buf, 0);
      const std::int64_t t = probe_now_ns();
      if (n >= 12) {
        ProbeArrival p{};
        std::memcpy(&p.seq, buf, 4);
        std::memcpy(&p.sent_ns, buf + 4, 8);
        p.recv_ns = t;
        r.arrivals.push_back(p);
        continue;
      }
      if (sender_done.load()) {
        if (quiet_since == 0) quiet_since = t;
        if (t - quiet_since > static_cast<std::int64_t>(linger_ms) * 1'000'000) break;
      }
    }
    close(s);
  });
  while (!receiver_ready.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::thread tx([&] {
    if (!detail::enter(from_ns, tx_error)) return;
    const int s = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, to_address.c_str(), &a.sin_addr);
    const std::int64_t period = static_cast<std::int64_t>(1e9 / rate_hz);
    std::int64_t next = probe_now_ns();
    for (std::uint32_t i = 0; i < count; ++i) {
      timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      unsigned char buf[12];
      const std::int64_t t = probe_now_ns();
      std::memcpy(buf, &i, 4);
      std::memcpy(buf + 4, &t, 8);
      if (sendto(s, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0 && tx_error.empty()) {
        tx_error = std::string("sendto: ") + std::strerror(errno);
      }
      next += period;
    }
    close(s);
  });
  tx.join();
  sender_done = true;
  rx.join();
  r.error = rx_error.empty() ? tx_error : rx_error;
  return r;
}

}  // namespace cellguard::net
