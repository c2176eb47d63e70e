// The impairment stage's decision model on its own (no root, no network): its statistics
// against what the parameters promise, computed here from probability, not from the model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "netem/impair_model.hpp"

namespace cellguard::net {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// Binomial count within 5 standard deviations of n p (a false failure about once in 1.7 million).
void expect_binomial(std::size_t hits, std::size_t n, double p, const char* what) {
  const double mean = static_cast<double>(n) * p;
  const double sd = std::sqrt(static_cast<double>(n) * p * (1.0 - p));
  EXPECT_NEAR(static_cast<double>(hits), mean, 5.0 * sd + 1.0) << what << ": " << hits << " of " << n;
}

ImpairParams parse(std::initializer_list<const char*> kv) {
  ImpairParams p;
  for (const char* a : kv) {
    std::string err;
    EXPECT_TRUE(set_param(p, a, err)) << a << ": " << err;
  }
  return p;
}

TEST(NetemModel, NoImpairmentPassesEveryPacketAtOnceInOrder_SR15) {
  ImpairModel m(1);
  for (std::int64_t t = 0; t < 1000 * kMs; t += kMs) {
    const Decision d = m.decide(t);
    ASSERT_FALSE(d.drop);
    ASSERT_EQ(d.due_ns, t);
    ASSERT_FALSE(d.duplicate);
    ASSERT_FALSE(d.reordered);
  }
}

TEST(NetemModel, DelayWithJitterStaysInItsBandAndKeepsOrderBehindOneQueue_SR15) {
  ImpairModel fifo(2);
  fifo.set(parse({"delay_ms=30", "jitter_ms=10"}), 0);
  std::int64_t last_due = 0;
  double sum_ms = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const std::int64_t t = static_cast<std::int64_t>(i) * 250'000;  // 4 kHz
    const Decision d = fifo.decide(t);
    ASSERT_FALSE(d.drop);
    ASSERT_GE(d.due_ns, t + 20 * kMs) << "below delay - jitter";
    ASSERT_GE(d.due_ns, last_due) << "a packet overtook the one ahead of it";
    last_due = d.due_ns;
    sum_ms += static_cast<double>(d.due_ns - t) / kMs;
  }
  // Behind a queue the delay is at least the drawn one, so its mean is at least the nominal.
  EXPECT_GE(sum_ms / n, 30.0 - 0.2);

  ImpairModel free_order(3);
  ImpairParams p = parse({"delay_ms=30", "jitter_ms=10", "jitter_fifo=false"});
  free_order.set(p, 0);
  double sum = 0.0;
  double sum2 = 0.0;
  std::size_t inversions = 0;
  last_due = 0;
  for (int i = 0; i < n; ++i) {
    const std::int64_t t = static_cast<std::int64_t>(i) * 250'000;
    const Decision d = free_order.decide(t);
    const double ms = static_cast<double>(d.due_ns - t) / kMs;
    ASSERT_GE(ms, 20.0 - 1e-6);
    ASSERT_LE(ms, 40.0 + 1e-6);
    sum += ms;
    sum2 += ms * ms;
    if (d.due_ns < last_due) ++inversions;
    last_due = std::max(last_due, d.due_ns);
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  // Uniform on [20, 40]: mean 30, variance 20^2 / 12; the mean's sd is 5.77 / sqrt(n).
  EXPECT_NEAR(mean, 30.0, 5.0 * 5.774 / std::sqrt(n));
  EXPECT_NEAR(var, 400.0 / 12.0, 2.0);
  EXPECT_GT(inversions, static_cast<std::size_t>(n / 10)) << "jitter without a queue reorders";
}

TEST(NetemModel, ReorderedPacketsAreHeldBackAndOvertaken_SR15) {
  ImpairModel m(4);
  m.set(parse({"delay_ms=2", "reorder_pct=10", "reorder_gap_ms=5"}), 0);
  const int n = 20000;
  std::size_t reordered = 0;
  std::size_t overtaken = 0;
  std::vector<Decision> ds;
  for (int i = 0; i < n; ++i) {
    const std::int64_t t = static_cast<std::int64_t>(i) * kMs;
    const Decision d = m.decide(t);
    if (d.reordered) {
      ++reordered;
      ASSERT_EQ(d.due_ns, t + 7 * kMs);
    } else {
      ASSERT_EQ(d.due_ns, t + 2 * kMs);
    }
    ds.push_back(d);
  }
  for (int i = 0; i + 1 < n; ++i) {
    if (ds[static_cast<std::size_t>(i)].reordered && ds[static_cast<std::size_t>(i) + 1].due_ns < ds[static_cast<std::size_t>(i)].due_ns) {
      ++overtaken;
    }
  }
  expect_binomial(reordered, static_cast<std::size_t>(n), 0.10, "reordered");
  // At 1 kHz with a 5 ms hold the next packet always overtakes, unless it is held back too.
  EXPECT_GE(overtaken, reordered * 8 / 10);
}

TEST(NetemModel, DuplicatesFollowTheirOriginal_SR15) {
  ImpairModel m(5);
  m.set(parse({"delay_ms=1", "duplicate_pct=20", "duplicate_gap_ms=0.5"}), 0);
  const int n = 20000;
  std::size_t dups = 0;
  for (int i = 0; i < n; ++i) {
    const Decision d = m.decide(static_cast<std::int64_t>(i) * kMs);
    ASSERT_FALSE(d.drop);
    if (d.duplicate) {
      ++dups;
      ASSERT_EQ(d.dup_due_ns, d.due_ns + kMs / 2);
    }
  }
  expect_binomial(dups, static_cast<std::size_t>(n), 0.20, "duplicated");
}

TEST(NetemModel, IndependentLossAtOneTenAndFiftyPercent_SR15) {
  for (const double pct : {1.0, 10.0, 50.0}) {
    ImpairModel m(6);
    ImpairParams p;
    p.loss_pct = pct;
    m.set(p, 0);
    const int n = 50000;
    std::size_t lost = 0;
    for (int i = 0; i < n; ++i) lost += m.decide(static_cast<std::int64_t>(i) * kMs).drop ? 1U : 0U;
    expect_binomial(lost, static_cast<std::size_t>(n), pct / 100.0, "lost");
  }
}

TEST(NetemModel, BurstsHaveTheirRateAndMeanLength_SR15) {
  ImpairModel m(7);
  m.set(parse({"burst_rate_hz=2", "burst_mean_ms=20"}), 0);
  // 400 s of packets every 0.5 ms.
  const std::int64_t step = kMs / 2;
  const std::int64_t end = 400'000 * kMs;
  std::size_t lost = 0;
  std::size_t total = 0;
  std::vector<double> burst_ms;
  std::int64_t burst_start = -1;
  for (std::int64_t t = 0; t < end; t += step) {
    const Decision d = m.decide(t);
    ++total;
    if (d.drop) {
      ASSERT_TRUE(d.burst);
      ++lost;
      if (burst_start < 0) burst_start = t;
    } else if (burst_start >= 0) {
      burst_ms.push_back(static_cast<double>(t - burst_start) / kMs);
      burst_start = -1;
    }
  }
  ASSERT_GT(burst_ms.size(), 500u);
  double mean = 0.0;
  for (const double b : burst_ms) mean += b;
  mean /= static_cast<double>(burst_ms.size());
  // Exponential sojourns: mean 20 ms (observed on a 0.5 ms grid: +-0.5 ms), sd of the mean
  // 20 / sqrt(bursts). Fraction of time in a burst: 20 / (20 + 500).
  EXPECT_NEAR(mean, 20.0, 5.0 * 20.0 / std::sqrt(static_cast<double>(burst_ms.size())) + 0.5);
  EXPECT_NEAR(static_cast<double>(burst_ms.size()) / 400.0, 2.0 * 500.0 / 520.0, 0.25);
  EXPECT_NEAR(static_cast<double>(lost) / static_cast<double>(total), 20.0 / 520.0, 0.008);
  // Some bursts are far longer than a 20 ms deadline, most are shorter: what makes them a test.
  EXPECT_GT(*std::max_element(burst_ms.begin(), burst_ms.end()), 60.0);

  // Switching bursts off ends the one in progress.
  std::int64_t t = end;
  while (!m.in_burst()) (void)m.decide(t += step);
  m.set(ImpairParams{}, t + 1);
  EXPECT_FALSE(m.decide(t + 2).drop);
}

TEST(NetemModel, SameSeedSameDecisions_SR15) {
  ImpairModel a(42);
  ImpairModel b(42);
  const ImpairParams p = parse({"delay_ms=5", "jitter_ms=3", "reorder_pct=5", "duplicate_pct=5", "loss_pct=5"});
  a.set(p, 0);
  b.set(p, 0);
  for (int i = 0; i < 5000; ++i) {
    const Decision x = a.decide(static_cast<std::int64_t>(i) * kMs);
    const Decision y = b.decide(static_cast<std::int64_t>(i) * kMs);
    ASSERT_EQ(x.drop, y.drop);
    ASSERT_EQ(x.due_ns, y.due_ns);
    ASSERT_EQ(x.duplicate, y.duplicate);
  }
}

TEST(NetemModel, BadParametersAreRejectedWithTheReason) {
  ImpairParams p;
  std::string err;
  EXPECT_FALSE(set_param(p, "delay", err));
  EXPECT_NE(err.find("key=value"), std::string::npos) << err;
  EXPECT_FALSE(set_param(p, "delay_ms=abc", err));
  EXPECT_NE(err.find("not a number"), std::string::npos) << err;
  EXPECT_FALSE(set_param(p, "loss_pct=101", err));
  EXPECT_NE(err.find("outside"), std::string::npos) << err;
  EXPECT_FALSE(set_param(p, "delay_ms=-1", err));
  EXPECT_FALSE(set_param(p, "delay_ms=nan", err));
  EXPECT_FALSE(set_param(p, "jitter_fifo=maybe", err));
  EXPECT_FALSE(set_param(p, "speed=3", err));
  EXPECT_NE(err.find("unknown"), std::string::npos) << err;
  EXPECT_EQ(p.delay_ms, 0.0);
  EXPECT_EQ(p.loss_pct, 0.0);
}

}  // namespace
}  // namespace cellguard::net
