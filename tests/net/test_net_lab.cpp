// The network harness itself (as root): three hosts in their own namespaces joined by a bridge,
// traffic confined to them, and every impairment measured on a UDP probe whose datagrams carry
// their send time (the hosts share this machine's clock: exact one-way delays). Where the lab
// cannot be built the tests FAIL with the reason; they never skip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "netem/impair_model.hpp"
#include "netem_stage.hpp"
#include "netlab.hpp"
#include "udp_probe.hpp"

namespace cellguard::net {
namespace {

std::string tmp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("cellguard-net-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

class NetLabTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    lab_ = NetLab::create(cell_hosts(), error);
    ASSERT_NE(lab_, nullptr) << "the network lab could not be built (this test needs root): " << error;
  }
  ProbeResult probe(const std::string& from, const std::string& to, std::size_t n, double hz, int port = 47000) {
    return udp_probe(lab_->ns_path(from), lab_->ns_path(to), lab_->host(to).address, port, n, hz);
  }
  std::unique_ptr<NetLab> lab_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

void expect_binomial(std::size_t hits, std::size_t n, double p, const std::string& what) {
  const double mean = static_cast<double>(n) * p;
  const double sd = std::sqrt(static_cast<double>(n) * p * (1.0 - p));
  EXPECT_NEAR(static_cast<double>(hits), mean, 5.0 * sd + 1.0) << what << ": " << hits << " of " << n;
}

TEST_F(NetLabTest, EveryHostHasLoopbackAndOneInterfaceWithItsAddress_SR15) {
  for (const HostSpec& h : lab_->hosts()) {
    const CmdResult links = lab_->run(h.name, {"ip", "-o", "link", "show"});
    ASSERT_TRUE(links.ok()) << links.output;
    std::size_t n = 0;
    for (char c : links.output) n += c == '\n' ? 1 : 0;
    EXPECT_EQ(n, 2u) << h.name << ": " << links.output;
    EXPECT_NE(links.output.find("lo:"), std::string::npos);
    EXPECT_NE(links.output.find(std::string(kHostInterface) + "@"), std::string::npos);
    const CmdResult addr = lab_->run(h.name, {"ip", "-o", "-4", "addr", "show", "dev", kHostInterface});
    EXPECT_NE(addr.output.find(h.address + "/24"), std::string::npos) << addr.output;
  }
}

TEST_F(NetLabTest, HostsReachEachOtherAndNothingElse_SR15) {
  const ProbeResult r = probe("controller", "robot", 500, 1000.0);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.unique(), 500u);
  EXPECT_EQ(r.duplicates(), 0u);
  const ProbeResult back = probe("sensor", "controller", 200, 1000.0);
  EXPECT_EQ(back.unique(), 200u);
  // No route out of the lab: the only network a host knows is its /24.
  for (const HostSpec& h : lab_->hosts()) {
    const CmdResult route = lab_->run(h.name, {"ip", "route", "get", "192.0.2.1"});
    EXPECT_FALSE(route.ok()) << h.name << " has a route out of the lab: " << route.output;
  }
  // And nothing of the lab is in this machine's own namespace: no interface of it, no route to it.
  const CmdResult own = run_command("", {"ip", "-o", "link", "show"});
  for (const HostSpec& h : lab_->hosts()) {
    EXPECT_EQ(own.output.find(" " + h.name + "@"), std::string::npos) << own.output;
  }
  const CmdResult own_route = run_command("", {"ip", "-o", "route", "show", "to", "match", "10.42.0.1"});
  EXPECT_EQ(own_route.output.find("br0"), std::string::npos) << own_route.output;
}

TEST_F(NetLabTest, RandomLossOnOneDirectionOnly_SR15) {
  for (const double pct : {1.0, 10.0, 50.0}) {
    std::string error;
    ASSERT_TRUE(lab_->set_loss("controller", "robot", pct, error)) << error;
    const std::size_t n = 4000;
    const ProbeResult r = probe("controller", "robot", n, 4000.0);
    ASSERT_TRUE(r.error.empty()) << r.error;
    const std::size_t lost = n - r.unique();
    expect_binomial(lost, n, pct / 100.0, "lost at " + std::to_string(pct) + " %");
    EXPECT_EQ(lab_->dropped("controller", "robot"), lost) << "the filter's counter is the probe's loss";
    const ProbeResult back = probe("robot", "controller", 1000, 4000.0, 47001);
    EXPECT_EQ(back.unique(), 1000u) << "the other direction is not impaired";
  }
  std::string error;
  ASSERT_TRUE(lab_->set_loss("controller", "robot", 0.0, error)) << error;
  EXPECT_EQ(probe("controller", "robot", 1000, 4000.0).unique(), 1000u);
}

TEST_F(NetLabTest, PartitionIsAsymmetricAndEnds_SR15) {
  std::string error;
  ASSERT_TRUE(lab_->set_partition("robot", "controller", true, error)) << error;
  EXPECT_EQ(probe("robot", "controller", 300, 1000.0).unique(), 0u);
  EXPECT_EQ(probe("controller", "robot", 300, 1000.0, 47001).unique(), 300u);
  EXPECT_EQ(probe("sensor", "controller", 300, 1000.0, 47002).unique(), 300u) << "only that link is cut";
  ASSERT_TRUE(lab_->set_partition("robot", "controller", false, error)) << error;
  EXPECT_EQ(probe("robot", "controller", 300, 1000.0, 47003).unique(), 300u);
}

class NetemStageTest : public NetLabTest {
 protected:
  bool start_stage(const std::string& params, const std::string& log, std::uint64_t seed = 7) {
    std::string error;
    const bool ok = stage_.start(*lab_, CELLGUARD_NETEM_EXE, "controller", "robot", 13, params, seed, tmp_path(log), error);
    EXPECT_TRUE(ok) << error;
    return ok;
  }
  NetemStage stage_;
};

TEST_F(NetemStageTest, DelayAndJitterAsConfiguredOrderKept_SR15) {
  ASSERT_TRUE(start_stage("delay_ms=30 jitter_ms=5", "delay.jsonl", 21));
  const ProbeResult r = probe("controller", "robot", 1000, 1000.0);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.unique(), 1000u);
  EXPECT_EQ(r.reordered(), 0u) << "jitter behind one queue keeps the order";
  const auto d = r.delays_ms();
  // The oracle: the same model with the same seed, fed the datagrams' send times (only the
  // probe crosses this link, so the stage decided exactly these packets in this order). Each
  // datagram must arrive no earlier than its due time and shortly after it: the difference is
  // the stage's own wake-up latency plus the veth hop.
  ImpairModel oracle(21);
  ImpairParams p;
  p.delay_ms = 30.0;
  p.jitter_ms = 5.0;
  oracle.set(p, 0);
  std::vector<double> late_ms;
  std::vector<ProbeArrival> in_order = r.arrivals;
  std::sort(in_order.begin(), in_order.end(), [](const ProbeArrival& a, const ProbeArrival& b) { return a.seq < b.seq; });
  for (const ProbeArrival& a : in_order) {
    const Decision dec = oracle.decide(a.sent_ns);
    late_ms.push_back(static_cast<double>(a.recv_ns - dec.due_ns) * 1e-6);
    EXPECT_GE(dec.due_ns - a.sent_ns, 25'000'000) << "the model itself stays in its band";
  }
  EXPECT_GE(*std::min_element(late_ms.begin(), late_ms.end()), -0.2) << "a datagram left before its due time";
  EXPECT_LT(percentile(late_ms, 0.5), 1.0);
  EXPECT_LT(percentile(late_ms, 0.99), 15.0) << "(this VM stalls for milliseconds)";
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 25.0 - 0.2);
  // The reverse direction is not impaired.
  const ProbeResult back = probe("robot", "controller", 300, 1000.0, 47001);
  EXPECT_LT(percentile(back.delays_ms(), 0.5), 2.0);
  std::printf("[measure] stage delay 30+-5 ms (FIFO): one-way p50 %.2f p99 %.2f max %.2f ms; after the model's due "
              "time p50 %.3f p99 %.3f max %.3f ms; %s\n",
              percentile(d, 0.5), percentile(d, 0.99), percentile(d, 1.0), percentile(late_ms, 0.5),
              percentile(late_ms, 0.99), percentile(late_ms, 1.0), stage_.stats().c_str());
  // Changed at run time, effective at once; cleared, the link is fast again.
  ASSERT_TRUE(stage_.set("delay_ms=5 jitter_ms=0").has_value());
  EXPECT_NEAR(percentile(probe("controller", "robot", 300, 1000.0, 47002).delays_ms(), 0.5), 5.0, 2.0);
  ASSERT_TRUE(stage_.clear().has_value());
  EXPECT_LT(percentile(probe("controller", "robot", 300, 1000.0, 47003).delays_ms(), 0.5), 2.0);
}

TEST_F(NetemStageTest, ReorderingAndDuplication_SR15) {
  ASSERT_TRUE(start_stage("delay_ms=1 reorder_pct=20 reorder_gap_ms=5 duplicate_pct=10", "reorder.jsonl"));
  const std::size_t n = 3000;
  const ProbeResult r = probe("controller", "robot", n, 1000.0);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.unique(), n);
  // A packet held 5 ms at 1 kHz is overtaken by the next ~5: it arrives after a higher number.
  // The stage counts the packets it held back; the probe sees them out of order.
  const std::string stats = stage_.stats();
  const long long held_back = NetemStage::field(stats, "reordered").value_or(-1);
  expect_binomial(static_cast<std::size_t>(held_back), n, 0.20, "held back");
  EXPECT_GE(r.reordered(), static_cast<std::size_t>(held_back) * 8 / 10) << stats;
  expect_binomial(r.duplicates(), n, 0.10, "duplicates");
  EXPECT_EQ(static_cast<long long>(r.duplicates()), NetemStage::field(stats, "duplicated").value_or(-1)) << stats;
  std::printf("[measure] stage reorder 20 %% / duplicate 10 %%: %zu of %zu out of order, %zu duplicates; %s\n",
              r.reordered(), n, r.duplicates(), stats.c_str());
}

TEST_F(NetemStageTest, BurstLossAndNoBypassWhenTheStageIsGone_SR15) {
  ASSERT_TRUE(start_stage("burst_rate_hz=4 burst_mean_ms=25", "burst.jsonl", 11));
  const std::size_t n = 8000;  // 8 s at 1 kHz
  const ProbeResult r = probe("controller", "robot", n, 1000.0);
  // Runs of consecutive losses, as the bursts make them.
  std::vector<bool> got(n, false);
  for (const auto& a : r.arrivals) got[a.seq] = true;
  std::vector<int> runs;
  int run = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!got[i]) {
      ++run;
    } else if (run > 0) {
      runs.push_back(run);
      run = 0;
    }
  }
  ASSERT_GT(runs.size(), 10u);
  double mean = 0.0;
  for (int x : runs) mean += x;
  mean /= static_cast<double>(runs.size());
  // Mean burst 25 ms at 1 kHz: ~25 consecutive datagrams (loose: few bursts in 8 s).
  EXPECT_GT(mean, 10.0);
  EXPECT_LT(mean, 60.0);
  EXPECT_GT(*std::max_element(runs.begin(), runs.end()), 20) << "some bursts outlast a 20 ms deadline";
  std::printf("[measure] stage bursts 4 Hz x 25 ms: %zu bursts, mean %.1f datagrams, longest %d; %s\n", runs.size(),
              mean, *std::max_element(runs.begin(), runs.end()), stage_.stats().c_str());
  // The queue has no bypass: a dead stage cuts the link instead of leaving it unimpaired.
  stage_.crash();
  EXPECT_EQ(probe("controller", "robot", 200, 1000.0, 47001).unique(), 0u);
  stage_.stop();
  EXPECT_EQ(probe("controller", "robot", 200, 1000.0, 47002).unique(), 200u) << "the rule is gone with the stage";
}

TEST(NetLabErrors, BadHostsAreRejectedWithTheReason) {
  std::string error;
  EXPECT_EQ(NetLab::create({{"Controller", "10.42.0.1"}}, error), nullptr);
  EXPECT_NE(error.find("1-10 characters"), std::string::npos) << error;
  EXPECT_EQ(NetLab::create({{"a", "10.42.0.300"}}, error), nullptr);
  EXPECT_NE(error.find("not an IPv4"), std::string::npos) << error;
  EXPECT_EQ(NetLab::create({}, error), nullptr);
}

TEST(NetLabErrors, WithoutPrivilegeTheLabFailsLoudlyNamingWhy) {
  // An unprivileged user namespace has no CAP_NET_ADMIN/CAP_SYS_ADMIN over this machine's
  // namespaces: building the lab there must fail, and say why.
  const CmdResult r = run_command("", {"unshare", "--user", CELLGUARD_NETLAB_PROBE_EXE});
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("network lab:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("need root"), std::string::npos) << r.output;
  EXPECT_EQ(sweep_stale_labs(), 0) << "nothing may be left behind";
}

}  // namespace
}  // namespace cellguard::net
