#include "cellguard/hil/link_judge.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace cellguard::hil {

namespace {

std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }
double ns_to_ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
}

void max_opt(std::optional<double>& m, const std::optional<double>& v) {
  if (v && (!m || *v > *m)) m = v;
}

const char* stream_name(core::StreamId s) {
  switch (s) {
    case core::StreamId::kCamera: return "camera";
    case core::StreamId::kKinect: return "kinect";
    case core::StreamId::kRobot: return "robot";
    case core::StreamId::kExternalSkeleton: return "external_skeleton";
    case core::StreamId::kCount: break;
  }
  return "?";
}

}  // namespace

LinkJudgeResult judge_link(const std::vector<RobotSample>& robot, const std::vector<TickSample>& ticks,
                           const std::vector<ConsumedRecord>& consumed, const LinkJudgeConfig& cfg, std::int64_t from_ns,
                           std::int64_t to_ns) {
  LinkJudgeResult r;
  const std::int64_t deadline = ms_to_ns(cfg.override_deadline_ms);
  const std::int64_t period = ms_to_ns(cfg.robot_period_ms);
  const std::int64_t holdoff = ms_to_ns(cfg.resume_holdoff_ms);
  std::unordered_map<std::uint64_t, std::int64_t> made_at;  // override seq -> controller tick
  made_at.reserve(ticks.size());
  for (const TickSample& t : ticks) made_at[t.override_seq] = t.now_ns;
  auto window_s = [from_ns](std::int64_t t) { return static_cast<double>(t - from_ns) * 1e-9; };

  // ---- the robot's periods ------------------------------------------------------------------
  std::size_t first = robot.size();
  std::size_t last = robot.size();
  for (std::size_t i = 0; i < robot.size(); ++i) {
    if (robot[i].t_ns >= from_ns && first == robot.size()) first = i;
    if (robot[i].t_ns < to_ns) last = i + 1;
  }
  if (first >= last) {
    r.pass = false;
    r.failures.push_back("no robot period in the window");
    return r;
  }
  std::vector<bool> known(robot.size(), false);
  std::vector<std::int64_t> age(robot.size(), 0);
  for (std::size_t i = 0; i < robot.size(); ++i) {
    const auto it = made_at.find(robot[i].override_seq);
    if (it != made_at.end() && robot[i].override_seq != 0) {
      known[i] = true;
      age[i] = robot[i].t_ns - it->second;
    }
  }
  auto fresh = [&](std::size_t i, std::int64_t slack) { return known[i] && age[i] <= deadline + slack; };
  std::vector<double> made_over;
  std::vector<double> delays;
  std::uint64_t last_seq = 0;
  for (std::size_t i = first; i < last; ++i) {
    const RobotSample& s = robot[i];
    ++r.rows;
    if (!known[i]) ++r.rows_unknown_seq;
    if (!s.stopping() && known[i]) {
      ++r.rows_applied;
      r.oldest_applied_ms = std::max(r.oldest_applied_ms, ns_to_ms(age[i]));
      if (age[i] > deadline) ++r.rows_too_old;
    }
    if (!known[i]) continue;
    const std::int64_t made_truth = s.t_ns - age[i];
    if (s.made_ns != 0) {
      ++r.made_rows;
      if (s.made_ns > made_truth) ++r.made_later_than_truth;
      made_over.push_back(ns_to_ms(made_truth - s.made_ns));
    }
    if (s.override_seq != last_seq) delays.push_back(ns_to_ms(s.rx_ns - made_truth));
    last_seq = s.override_seq;
  }
  r.made_overestimate_p50_ms = pct(made_over, 0.5);
  r.made_overestimate_max_ms = pct(made_over, 1.0);
  r.override_delay_p50_ms = pct(delays, 0.5);
  r.override_delay_max_ms = pct(delays, 1.0);
  if (r.rows_too_old > 0) {
    r.failures.push_back("the robot applied " + std::to_string(r.rows_too_old) +
                         " periods of motion from overrides older than the deadline (oldest " +
                         std::to_string(r.oldest_applied_ms) + " ms)");
  }
  if (r.made_later_than_truth > 0) {
    r.failures.push_back(std::to_string(r.made_later_than_truth) +
                         " robot periods dated their override later than it was made (clock estimate not conservative)");
  }

  // Gaps: runs of periods whose newest override is past its deadline.
  std::size_t i = first;
  while (i < last) {
    if (fresh(i, 0)) {
      ++i;
      continue;
    }
    OverrideGap g;
    // A gap already open when the window starts is judged from its real start (the periods
    // before the window are in the log too): else its stop time would be counted from the
    // window's first period, as if the robot had stopped late.
    std::size_t start = i;
    if (start == first) {
      while (start > 0 && !fresh(start - 1, 0)) --start;
    }
    const std::int64_t made0 = known[start] ? robot[start].t_ns - age[start] : robot[start].t_ns - deadline;
    g.start_s = window_s(made0 + deadline);
    std::size_t end = start;
    while (end < last && !fresh(end, 0)) ++end;
    g.end_s = window_s(end < last ? robot[end].t_ns : robot[last - 1].t_ns);
    g.length_ms = (g.end_s - g.start_s) * 1e3;
    for (std::size_t k = start; k < end; ++k) {
      if (!g.stop_ms && k > 0) g.stall_ms = std::max(g.stall_ms, ns_to_ms(robot[k].t_ns - robot[k - 1].t_ns));
      if (robot[k].stopping()) {
        if (!g.stop_ms) {
          g.stop_ms = ns_to_ms(robot[k].t_ns - made0);
          if (robot[start].rx_ns != 0) g.stop_after_rx_ms = ns_to_ms(robot[k].t_ns - robot[start].rx_ns);
        }
      } else if (!fresh(k, period)) {
        ++g.rows_not_stopped;
      }
    }
    // Recovery: the robot's own stop cleared after the first fresh override, before the next gap.
    if (end < last) {
      const std::int64_t fresh_rx = robot[end].rx_ns;
      for (std::size_t k = end; k < last && fresh(k, 0); ++k) {
        if (!robot[k].protective_stop) {
          g.resume_ms = ns_to_ms(robot[k].t_ns - fresh_rx);
          break;
        }
      }
    }
    g.pass = g.rows_not_stopped == 0;
    if (!g.pass) {
      r.failures.push_back("gap at " + std::to_string(g.start_s) + " s: " + std::to_string(g.rows_not_stopped) +
                           " periods applied motion past the deadline + 1 period, stop after " +
                           (g.stop_ms ? std::to_string(*g.stop_ms) : std::string("never")) + " ms");
    }
    max_opt(r.max_stop_ms, g.stop_ms);
    max_opt(r.max_resume_ms, g.resume_ms);
    r.gaps.push_back(g);
    i = end;
  }
  // Hold-off: every resume in the window had fresh overrides throughout the hold-off before it.
  for (std::size_t k = std::max<std::size_t>(first, 1); k < last; ++k) {
    if (!(robot[k - 1].protective_stop && !robot[k].protective_stop)) continue;
    ++r.resumes;
    const std::int64_t since = robot[k].t_ns - holdoff + period;
    for (std::size_t m = k; m-- > 0 && robot[m].t_ns >= since;) {
      if (!fresh(m, period)) {
        ++r.holdoff_violations;
        r.failures.push_back("resume at " + std::to_string(window_s(robot[k].t_ns)) +
                             " s without the hold-off of fresh overrides");
        break;
      }
    }
  }
  {
    const std::int64_t after = r.gaps.empty() ? from_ns : from_ns + static_cast<std::int64_t>(r.gaps.back().end_s * 1e9);
    for (std::size_t k = first; k < last; ++k) {
      if (robot[k].t_ns >= after && !robot[k].stopping() && known[k]) r.moving_at_end = true;
    }
  }

  // ---- the controller's inputs (SR-01) ------------------------------------------------------
  for (const core::StreamId sid : cfg.streams) {
    const auto si = static_cast<std::size_t>(sid);
    const std::int64_t max_age = ms_to_ns(cfg.max_age_ms[si]);
    const std::int64_t bound = max_age + 2 * ms_to_ns(cfg.loop_period_ms);
    const std::uint64_t mask = 0xFULL << (4U * static_cast<unsigned>(sid));
    std::vector<const ConsumedRecord*> recs;
    for (const ConsumedRecord& c : consumed) {
      if (c.stream == sid) recs.push_back(&c);
    }
    std::size_t p = 0;
    std::int64_t newest = 0;
    std::int64_t prev_tick = 0;
    std::optional<StreamGap> open;
    std::int64_t open_ref = 0;
    auto close = [&]() {
      if (!open) return;
      open->pass = open->ticks_not_stopped == 0;
      if (!open->pass) {
        r.failures.push_back(std::string(stream_name(sid)) + " stale at " + std::to_string(open->start_s) + " s: " +
                             std::to_string(open->ticks_not_stopped) + " ticks past max age + 2 loop periods without a stop");
      }
      max_opt(r.max_stream_stop_ms, open->stop_ms);
      r.stream_gaps.push_back(*open);
      open.reset();
    };
    for (const TickSample& t : ticks) {
      while (p < recs.size() && recs[p]->tick_ns <= t.now_ns) {
        newest = std::max(newest, recs[p]->stamp_ns);
        ++p;
      }
      const std::int64_t spacing = prev_tick != 0 ? t.now_ns - prev_tick : 0;
      prev_tick = t.now_ns;
      if (t.now_ns < from_ns || t.now_ns >= to_ns || newest == 0) continue;
      const std::int64_t a = t.now_ns - newest;
      const bool stopped = t.mode == core::SafetyMode::kProtectiveStop && (t.reasons & mask) != 0;
      if (a > max_age) {
        // One gap until the stream is fresh again: records that arrive already past their max
        // age (a delayed link) extend it; the stop is measured from the first staleness.
        if (!open) {
          open = StreamGap{};
          open->stream = sid;
          open->start_s = window_s(newest + max_age);
          open->bound_ms = ns_to_ms(bound);
          open_ref = newest;
        }
        open->length_ms = ns_to_ms(t.now_ns - (open_ref + max_age));
        if (!open->stop_ms) open->stall_ms = std::max(open->stall_ms, ns_to_ms(spacing));
        if (stopped && !open->stop_ms) open->stop_ms = ns_to_ms(t.now_ns - open_ref);
        if (a > bound && !stopped) ++open->ticks_not_stopped;
      } else {
        close();
      }
    }
    close();
  }
  // Robot states dated by the controller against the robot's own sampling time (row seq - 1).
  std::vector<double> stamp_over;
  for (const ConsumedRecord& c : consumed) {
    if (c.stream != core::StreamId::kRobot || c.tick_ns < from_ns || c.tick_ns >= to_ns) continue;
    if (c.seq == 0 || c.seq > robot.size()) continue;
    const std::int64_t truth = robot[c.seq - 1].t_ns;
    ++r.robot_stamps;
    if (c.stamp_ns > truth) ++r.robot_stamps_later_than_truth;
    stamp_over.push_back(ns_to_ms(truth - c.stamp_ns));
  }
  r.robot_stamp_overestimate_p50_ms = pct(stamp_over, 0.5);
  r.robot_stamp_overestimate_max_ms = pct(stamp_over, 1.0);
  if (r.robot_stamps_later_than_truth > 0) {
    r.failures.push_back(std::to_string(r.robot_stamps_later_than_truth) +
                         " robot states stamped later than the robot sampled them (clock estimate not conservative)");
  }
  r.pass = r.failures.empty();
  return r;
}

nlohmann::json LinkJudgeResult::to_json() const {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json gaps_j = json::array();
  for (const OverrideGap& g : gaps) {
    gaps_j.push_back({{"start_s", g.start_s}, {"end_s", g.end_s}, {"length_ms", g.length_ms},
                      {"stop_ms", opt(g.stop_ms)}, {"stop_after_rx_ms", opt(g.stop_after_rx_ms)},
                      {"rows_not_stopped", g.rows_not_stopped}, {"resume_ms", opt(g.resume_ms)},
                      {"stall_ms", g.stall_ms}, {"pass", g.pass}});
  }
  json sg = json::array();
  for (const StreamGap& g : stream_gaps) {
    sg.push_back({{"stream", stream_name(g.stream)}, {"start_s", g.start_s}, {"length_ms", g.length_ms},
                  {"stop_ms", opt(g.stop_ms)}, {"bound_ms", g.bound_ms}, {"ticks_not_stopped", g.ticks_not_stopped},
                  {"stall_ms", g.stall_ms}, {"pass", g.pass}});
  }
  return {{"pass", pass},
          {"failures", failures},
          {"rows", rows},
          {"rows_applied", rows_applied},
          {"rows_unknown_seq", rows_unknown_seq},
          {"oldest_applied_ms", oldest_applied_ms},
          {"rows_too_old", rows_too_old},
          {"gaps", gaps_j},
          {"max_stop_ms", opt(max_stop_ms)},
          {"max_resume_ms", opt(max_resume_ms)},
          {"resumes", resumes},
          {"holdoff_violations", holdoff_violations},
          {"moving_at_end", moving_at_end},
          {"stream_gaps", sg},
          {"max_stream_stop_ms", opt(max_stream_stop_ms)},
          {"made_rows", made_rows},
          {"made_later_than_truth", made_later_than_truth},
          {"made_overestimate_p50_ms", made_overestimate_p50_ms},
          {"made_overestimate_max_ms", made_overestimate_max_ms},
          {"override_delay_p50_ms", override_delay_p50_ms},
          {"override_delay_max_ms", override_delay_max_ms},
          {"robot_stamps", robot_stamps},
          {"robot_stamps_later_than_truth", robot_stamps_later_than_truth},
          {"robot_stamp_overestimate_p50_ms", robot_stamp_overestimate_p50_ms},
          {"robot_stamp_overestimate_max_ms", robot_stamp_overestimate_max_ms}};
}

}  // namespace cellguard::hil
