#pragma once
// A network of hosts on this machine (issue 13, SR-15): one Linux network namespace per host
// (controller, robot, sensor node, ...), each with loopback and one interface "eth0" carrying
// its own address, joined by veth pairs to a bridge that lives in a namespace of its own
// ("switch"). Nothing is attached to the machine's own namespace: traffic between the hosts
// stays inside the lab, and a host has no route anywhere else.
//
// Faults between hosts are applied per direction of every link (asymmetric faults):
//   - nftables on the switch (table bridge cgnet, one chain per direction): random loss
//     (`numgen random`), partition (drop everything) -- losses in the network, unseen by the
//     sender;
//   - iptables NFQUEUE at the sending host's egress, per destination: packets go to the
//     userspace impairment stage (cellguard-netem: delay, jitter, reordering, duplication,
//     bursts), which runs in the sending host's namespace (this kernel's nftables has no
//     `queue` statement, and the bridge family cannot queue).
//     The stage re-sends duplicates with firewall mark kNetemMark; marked packets skip the
//     queue. The queue has no bypass: with no stage listening, the link carries nothing (a
//     dead stage is a partition the test sees, never an unimpaired link).
//
// Needs root (CAP_NET_ADMIN and CAP_SYS_ADMIN: `ip netns add` mounts /run/netns). Where the lab
// cannot be built, create() fails with the reason; the tests then FAIL, they never skip.
// Labs are named cgnet<pid>-<n>-<host>; a lab left by a killed process is removed by the next
// create() (sweep_stale_labs). Not real-time code; start-up and test control only.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cellguard::net {

/// Firewall mark of packets the impairment stage injects itself (duplicates).
inline constexpr std::uint32_t kNetemMark = 0x13;
/// Interface name of every host's link to the switch (what config/dds/cell-network.xml names).
inline constexpr const char* kHostInterface = "eth0";

struct HostSpec {
  std::string name;     ///< [a-z0-9]{1,10}, e.g. "controller" -> namespace cgnet<pid>-<n>-controller
  std::string address;  ///< IPv4 address on the lab's /24, e.g. "10.42.0.1"
};

/// The three hosts of a cell as config/dds/cell-network.xml lists them.
[[nodiscard]] std::vector<HostSpec> cell_hosts();

struct CmdResult {
  int status{-1};      ///< exit status, 128 + signal, or -1 when it could not run
  std::string output;  ///< stdout and stderr
  [[nodiscard]] bool ok() const noexcept { return status == 0; }
};

/// Runs argv (argv[0] looked up in PATH) in the network namespace at netns_path ("" = this
/// process's), waits for it, returns its status and output. stdin_text is fed to its stdin.
[[nodiscard]] CmdResult run_command(const std::string& netns_path, const std::vector<std::string>& argv,
                                    const std::string& stdin_text = "");

/// Removes the namespaces of labs whose process is gone. Returns how many were removed.
int sweep_stale_labs();

class NetLab {
 public:
  /// Builds the lab. nullptr with a reason in `error` when any step fails (and nothing left
  /// behind). The reason names the failed command and its output.
  static std::unique_ptr<NetLab> create(const std::vector<HostSpec>& hosts, std::string& error);
  NetLab(const NetLab&) = delete;
  NetLab& operator=(const NetLab&) = delete;
  /// Deletes every namespace of the lab (interfaces and filters go with them). Processes still
  /// running in a host keep their namespace alive but lose its name: stop them first.
  ~NetLab();

  [[nodiscard]] const std::vector<HostSpec>& hosts() const noexcept { return hosts_; }
  [[nodiscard]] const HostSpec& host(const std::string& name) const;
  /// Namespace name and path (/run/netns/<name>) of a host; "switch" is the bridge's.
  [[nodiscard]] std::string ns_name(const std::string& host) const;
  [[nodiscard]] std::string ns_path(const std::string& host) const;

  /// Runs a command on a host (see run_command).
  [[nodiscard]] CmdResult run(const std::string& host, const std::vector<std::string>& argv,
                              const std::string& stdin_text = "") const;

  /// Random loss of `percent` (0..100, resolution 0.01 %) of the packets from -> to; 0 clears.
  bool set_loss(const std::string& from, const std::string& to, double percent, std::string& error);
  /// Drops every packet from -> to (on) or none (off). A symmetric partition is both directions.
  bool set_partition(const std::string& from, const std::string& to, bool on, std::string& error);
  /// Sends the packets from -> to through NFQUEUE `queue` (the stage must run on `from`), or
  /// takes them out of it again.
  bool set_queue(const std::string& from, const std::string& to, int queue, bool on, std::string& error);
  /// Packets dropped by the nftables rule of from -> to since it was last set.
  [[nodiscard]] std::uint64_t dropped(const std::string& from, const std::string& to) const;

 private:
  NetLab() = default;
  bool build(std::string& error);
  bool nft_link(const std::string& from, const std::string& to, const std::string& rule, std::string& error);

  std::string prefix_;
  std::vector<HostSpec> hosts_;
  std::vector<std::string> created_;  // namespace names, in creation order
};

}  // namespace cellguard::net
