// cellguard-netem: the userspace impairment stage of the network harness (tests/net, issue 13).
// The kernel here has no netem; iptables sends the packets of one link direction to an NFQUEUE
// (NetLab::set_queue) and this process, running in the sending host's network namespace, holds
// each packet until the time ImpairModel decided, then lets it go (NF_ACCEPT), drops it, or lets
// it go and sends a copy after it (duplication; the copy carries firewall mark kNetemMark so it
// does not come back through the queue).
//
//   cellguard-netem --queue N [--seed S] [key=value ...]
//
// key=value as ImpairParams (delay_ms=30 jitter_ms=5 reorder_pct=10 ...). Commands on stdin,
// one per line: `set key=value ...` (changes only the keys given), `clear` (no impairment),
// `stats` (prints a stats line), `quit`. Output on stdout, JSON lines: {"event": "ready", ...}
// once the queue is bound, {"event": "set", ...} after each change (with the time it took
// effect), {"event": "stats", ...} on `stats` and at exit. On quit or SIGTERM every held
// packet is released first. Exit 0 clean, 1 when the queue cannot be bound (not root? another
// process on the queue?), 2 bad arguments.
#include <arpa/inet.h>
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <linux/netfilter.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

#include "../netlab.hpp"
#include "impair_model.hpp"

namespace {

using cellguard::net::Decision;
using cellguard::net::ImpairModel;
using cellguard::net::ImpairParams;

volatile sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Held {
  std::int64_t due_ns;
  std::uint64_t order;  // FIFO among equal due times
  std::uint32_t id;     // NFQUEUE packet id; 0 for a copy
  int copy;             // index into copies, -1 for a verdict
  bool operator>(const Held& o) const { return due_ns != o.due_ns ? due_ns > o.due_ns : order > o.order; }
};

struct Copy {
  sockaddr_in dst{};
  std::vector<unsigned char> payload;  // UDP payload
};

struct Stats {
  std::uint64_t packets{0};
  std::uint64_t dropped{0};
  std::uint64_t burst_dropped{0};
  std::uint64_t reordered{0};
  std::uint64_t duplicated{0};
  std::uint64_t duplicate_failed{0};  // not UDP, or the send failed
  std::uint64_t released{0};
  std::uint64_t verdict_errors{0};
  std::uint64_t recv_errors{0};
  std::int64_t max_late_ns{0};  // verdict time - due time, worst
  double sum_late_ns{0.0};
  std::uint64_t max_held{0};
};

struct Stage {
  nfq_handle* h{nullptr};
  nfq_q_handle* qh{nullptr};
  int dup_socket{-1};
  ImpairModel model;
  std::priority_queue<Held, std::vector<Held>, std::greater<>> held;
  std::vector<Copy> copies;
  std::vector<int> free_copies;
  std::uint64_t order{0};
  Stats stats;
  std::int64_t now{0};

  explicit Stage(std::uint64_t seed) : model(seed) {}

  void verdict(std::uint32_t id, std::uint32_t v) {
    if (nfq_set_verdict(qh, id, v, 0, nullptr) < 0) ++stats.verdict_errors;
  }

  int store_copy(const unsigned char* pkt, int len) {
    // Duplicates are re-sent as UDP datagrams from this host (same destination address and
    // port; DDS matches data by its own GUIDs, not by the source port).
    if (len < static_cast<int>(sizeof(iphdr))) return -1;
    const auto* ip = reinterpret_cast<const iphdr*>(pkt);
    if (ip->version != 4 || ip->protocol != IPPROTO_UDP) return -1;
    const int ihl = ip->ihl * 4;
    if (len < ihl + static_cast<int>(sizeof(udphdr))) return -1;
    const auto* udp = reinterpret_cast<const udphdr*>(pkt + ihl);
    const int payload = len - ihl - static_cast<int>(sizeof(udphdr));
    int slot;
    if (!free_copies.empty()) {
      slot = free_copies.back();
      free_copies.pop_back();
    } else {
      slot = static_cast<int>(copies.size());
      copies.emplace_back();
    }
    Copy& c = copies[static_cast<std::size_t>(slot)];
    c.dst.sin_family = AF_INET;
    c.dst.sin_addr.s_addr = ip->daddr;
    c.dst.sin_port = udp->dest;
    c.payload.assign(pkt + ihl + sizeof(udphdr), pkt + ihl + sizeof(udphdr) + payload);
    return slot;
  }

  void on_packet(std::uint32_t id, const unsigned char* pkt, int len) {
    ++stats.packets;
    const Decision d = model.decide(now);
    if (d.drop) {
      ++stats.dropped;
      if (d.burst) ++stats.burst_dropped;
      verdict(id, NF_DROP);
      return;
    }
    if (d.reordered) ++stats.reordered;
    held.push({d.due_ns, order++, id, -1});
    if (d.duplicate) {
      const int slot = store_copy(pkt, len);
      if (slot < 0) {
        ++stats.duplicate_failed;
      } else {
        held.push({d.dup_due_ns, order++, 0, slot});
      }
    }
    stats.max_held = std::max<std::uint64_t>(stats.max_held, held.size());
  }

  void release(const Held& e, std::int64_t t) {
    if (e.copy < 0) {
      verdict(e.id, NF_ACCEPT);
      ++stats.released;
    } else {
      Copy& c = copies[static_cast<std::size_t>(e.copy)];
      const ssize_t n = sendto(dup_socket, c.payload.data(), c.payload.size(), 0,
                               reinterpret_cast<const sockaddr*>(&c.dst), sizeof c.dst);
      if (n == static_cast<ssize_t>(c.payload.size())) {
        ++stats.duplicated;
      } else {
        ++stats.duplicate_failed;
      }
      free_copies.push_back(e.copy);
    }
    const std::int64_t late = t - e.due_ns;
    stats.max_late_ns = std::max(stats.max_late_ns, late);
    stats.sum_late_ns += static_cast<double>(late);
  }

  void release_due(std::int64_t t) {
    while (!held.empty() && held.top().due_ns <= t) {
      const Held e = held.top();
      held.pop();
      release(e, t);
    }
  }

  void release_all() {
    const std::int64_t t = now_ns();
    while (!held.empty()) {
      const Held e = held.top();
      held.pop();
      release(e, std::max(t, e.due_ns));
    }
  }
};

int on_nfq(nfq_q_handle*, nfgenmsg*, nfq_data* nfa, void* data) {
  auto* st = static_cast<Stage*>(data);
  const nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == nullptr) return 0;
  unsigned char* payload = nullptr;
  const int len = nfq_get_payload(nfa, &payload);
  st->on_packet(ntohl(ph->packet_id), payload, len);
  return 0;
}

void print_stats(const Stage& s) {
  const double mean_late_us =
      s.stats.released + s.stats.duplicated > 0
          ? s.stats.sum_late_ns / static_cast<double>(s.stats.released + s.stats.duplicated) * 1e-3
          : 0.0;
  std::printf("{\"event\": \"stats\", \"t_ns\": %" PRId64 ", \"packets\": %" PRIu64 ", \"dropped\": %" PRIu64
              ", \"burst_dropped\": %" PRIu64 ", \"reordered\": %" PRIu64 ", \"duplicated\": %" PRIu64
              ", \"duplicate_failed\": %" PRIu64 ", \"released\": %" PRIu64 ", \"held\": %zu, \"max_held\": %" PRIu64
              ", \"verdict_errors\": %" PRIu64 ", \"recv_errors\": %" PRIu64
              ", \"late_mean_us\": %.1f, \"late_max_us\": %.1f}\n",
              now_ns(), s.stats.packets, s.stats.dropped, s.stats.burst_dropped, s.stats.reordered, s.stats.duplicated,
              s.stats.duplicate_failed, s.stats.released, s.held.size(), s.stats.max_held, s.stats.verdict_errors,
              s.stats.recv_errors, mean_late_us, static_cast<double>(s.stats.max_late_ns) * 1e-3);
  std::fflush(stdout);
}

bool apply_words(ImpairParams& p, std::istringstream& words, std::string& error) {
  std::string w;
  while (words >> w) {
    if (!cellguard::net::set_param(p, w, error)) return false;
  }
  return true;
}

int usage(const char* why) {
  std::fprintf(stderr, "cellguard-netem: %s\nusage: cellguard-netem --queue N [--seed S] [key=value ...]\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int queue = -1;
  std::uint64_t seed = 1;
  ImpairParams params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--queue" && i + 1 < argc) {
      queue = std::atoi(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--help") {
      return usage("the userspace impairment stage (tests/net/README.md)") == 2 ? 0 : 0;
    } else {
      std::string error;
      if (!cellguard::net::set_param(params, a, error)) return usage(error.c_str());
    }
  }
  if (queue < 0 || queue > 65535) return usage("--queue N (0..65535) is required");

  Stage st(seed);
  st.now = now_ns();
  st.model.set(params, st.now);
  st.h = nfq_open();
  if (st.h == nullptr) {
    std::fprintf(stderr, "cellguard-netem: nfq_open: %s (needs CAP_NET_ADMIN)\n", std::strerror(errno));
    return 1;
  }
  st.qh = nfq_create_queue(st.h, static_cast<std::uint16_t>(queue), &on_nfq, &st);
  if (st.qh == nullptr) {
    std::fprintf(stderr, "cellguard-netem: cannot bind queue %d: %s\n", queue, std::strerror(errno));
    nfq_close(st.h);
    return 1;
  }
  if (nfq_set_mode(st.qh, NFQNL_COPY_PACKET, 0xffff) < 0) {
    std::fprintf(stderr, "cellguard-netem: nfq_set_mode failed\n");
    return 1;
  }
  // Room for every packet a long delay holds (1 kHz streams x several topics x seconds).
  (void)nfq_set_queue_maxlen(st.qh, 65536);
  (void)nfnl_rcvbufsiz(nfq_nfnlh(st.h), 16 * 1024 * 1024);
  st.dup_socket = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const unsigned mark = cellguard::net::kNetemMark;
  if (st.dup_socket < 0 || setsockopt(st.dup_socket, SOL_SOCKET, SO_MARK, &mark, sizeof mark) != 0) {
    std::fprintf(stderr, "cellguard-netem: duplicate socket: %s\n", std::strerror(errno));
    return 1;
  }
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  const int fd = nfq_fd(st.h);
  std::printf("{\"event\": \"ready\", \"t_ns\": %" PRId64 ", \"queue\": %d, \"seed\": %" PRIu64 ", \"params\": \"%s\"}\n",
              now_ns(), queue, seed, cellguard::net::to_string(params).c_str());
  std::fflush(stdout);

  std::vector<char> buf(1 << 17);
  std::string line_buf;
  bool stdin_open = true;
  while (g_stop == 0) {
    st.now = now_ns();
    st.release_due(st.now);
    timespec timeout{0, 50'000'000};
    if (!st.held.empty()) {
      const std::int64_t wait = std::max<std::int64_t>(0, st.held.top().due_ns - now_ns());
      timeout = {static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    }
    pollfd fds[2] = {{fd, POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
    const int n = ppoll(fds, stdin_open ? 2 : 1, &timeout, nullptr);
    if (n < 0 && errno != EINTR) break;
    if (n <= 0) continue;
    if ((fds[0].revents & POLLIN) != 0) {
      // Everything waiting, without blocking: one wake-up may carry many packets.
      for (;;) {
        const ssize_t r = recv(fd, buf.data(), buf.size(), MSG_DONTWAIT);
        if (r < 0) {
          if (errno == ENOBUFS) ++st.stats.recv_errors;  // the kernel dropped queue messages
          break;
        }
        st.now = now_ns();
        nfq_handle_packet(st.h, buf.data(), static_cast<int>(r));
      }
    }
    if (stdin_open && (fds[1].revents & (POLLIN | POLLHUP)) != 0) {
      char cbuf[1024];
      const ssize_t r = read(STDIN_FILENO, cbuf, sizeof cbuf);
      if (r <= 0) {
        stdin_open = false;  // no controller: keep running with the current parameters
        continue;
      }
      line_buf.append(cbuf, static_cast<std::size_t>(r));
      std::size_t pos;
      while ((pos = line_buf.find('\n')) != std::string::npos) {
        const std::string line = line_buf.substr(0, pos);
        line_buf.erase(0, pos + 1);
        std::istringstream words(line);
        std::string cmd;
        words >> cmd;
        if (cmd == "quit") {
          g_stop = 1;
        } else if (cmd == "stats") {
          print_stats(st);
        } else if (cmd == "set" || cmd == "clear") {
          ImpairParams p = cmd == "clear" ? ImpairParams{} : st.model.params();
          std::string error;
          if (!apply_words(p, words, error)) {
            std::printf("{\"event\": \"error\", \"what\": \"%s\"}\n", error.c_str());
          } else {
            const std::int64_t t = now_ns();
            st.model.set(p, t);
            std::printf("{\"event\": \"set\", \"t_ns\": %" PRId64 ", \"params\": \"%s\"}\n", t,
                        cellguard::net::to_string(p).c_str());
          }
          std::fflush(stdout);
        } else if (!cmd.empty()) {
          std::printf("{\"event\": \"error\", \"what\": \"unknown command %s\"}\n", cmd.c_str());
          std::fflush(stdout);
        }
      }
    }
  }
  st.release_all();
  print_stats(st);
  nfq_destroy_queue(st.qh);
  nfq_close(st.h);
  close(st.dup_socket);
  return 0;
}
