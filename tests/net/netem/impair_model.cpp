#include "impair_model.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace cellguard::net {

namespace {

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end != nullptr && *end == '\0' && std::isfinite(out);
}

std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }

}  // namespace

bool set_param(ImpairParams& p, const std::string& assignment, std::string& error) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    error = "'" + assignment + "': expected key=value";
    return false;
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (key == "jitter_fifo") {
    if (text != "true" && text != "false") {
      error = "jitter_fifo: true or false";
      return false;
    }
    p.jitter_fifo = text == "true";
    return true;
  }
  double v = 0.0;
  if (!parse_number(text, v)) {
    error = key + ": '" + text + "' is not a number";
    return false;
  }
  struct Field {
    const char* name;
    double* value;
    double max;
  };
  const Field fields[] = {
      {"delay_ms", &p.delay_ms, 60000.0},       {"jitter_ms", &p.jitter_ms, 60000.0},
      {"reorder_pct", &p.reorder_pct, 100.0},   {"reorder_gap_ms", &p.reorder_gap_ms, 60000.0},
      {"duplicate_pct", &p.duplicate_pct, 100.0}, {"duplicate_gap_ms", &p.duplicate_gap_ms, 60000.0},
      {"loss_pct", &p.loss_pct, 100.0},         {"burst_rate_hz", &p.burst_rate_hz, 1000.0},
      {"burst_mean_ms", &p.burst_mean_ms, 60000.0},
  };
  for (const Field& f : fields) {
    if (key != f.name) continue;
    if (v < 0.0 || v > f.max) {
      std::ostringstream o;
      o << key << ": " << text << " is outside [0, " << f.max << "]";
      error = o.str();
      return false;
    }
    *f.value = v;
    return true;
  }
  error = "unknown parameter '" + key + "'";
  return false;
}

std::string to_string(const ImpairParams& p) {
  std::ostringstream o;
  o << "delay_ms=" << p.delay_ms << " jitter_ms=" << p.jitter_ms << " jitter_fifo=" << (p.jitter_fifo ? "true" : "false")
    << " reorder_pct=" << p.reorder_pct << " reorder_gap_ms=" << p.reorder_gap_ms
    << " duplicate_pct=" << p.duplicate_pct << " duplicate_gap_ms=" << p.duplicate_gap_ms
    << " loss_pct=" << p.loss_pct << " burst_rate_hz=" << p.burst_rate_hz << " burst_mean_ms=" << p.burst_mean_ms;
  return o.str();
}

std::int64_t ImpairModel::exp_ns(double mean_ms) {
  // Exponential sojourn, at least 1 µs (a burst is a time interval, not an instant).
  const double u = std::max(uniform(), 1e-12);
  return std::max<std::int64_t>(1000, ms_to_ns(-std::log(u) * mean_ms));
}

void ImpairModel::set(const ImpairParams& p, std::int64_t now_ns) {
  const bool bursts_before = p_.burst_rate_hz > 0.0 && p_.burst_mean_ms > 0.0;
  p_ = p;
  const bool bursts_now = p_.burst_rate_hz > 0.0 && p_.burst_mean_ms > 0.0;
  if (!bursts_now) {
    bad_ = false;
    next_switch_ns_ = -1;
  } else if (!bursts_before) {
    bad_ = false;
    next_switch_ns_ = now_ns + exp_ns(1000.0 / p_.burst_rate_hz);
  }
}

void ImpairModel::advance_bursts(std::int64_t now_ns) {
  if (next_switch_ns_ < 0) return;
  while (now_ns >= next_switch_ns_) {
    bad_ = !bad_;
    next_switch_ns_ += bad_ ? exp_ns(p_.burst_mean_ms) : exp_ns(1000.0 / p_.burst_rate_hz);
  }
}

Decision ImpairModel::decide(std::int64_t now_ns) {
  Decision d;
  advance_bursts(now_ns);
  if (bad_) {
    d.drop = true;
    d.burst = true;
    return d;
  }
  if (p_.loss_pct > 0.0 && uniform() * 100.0 < p_.loss_pct) {
    d.drop = true;
    return d;
  }
  double delay_ms = p_.delay_ms;
  if (p_.jitter_ms > 0.0) delay_ms += (2.0 * uniform() - 1.0) * p_.jitter_ms;
  d.due_ns = now_ns + ms_to_ns(std::max(0.0, delay_ms));
  if (p_.reorder_pct > 0.0 && uniform() * 100.0 < p_.reorder_pct) {
    // Held back; it does not hold back the ones behind it (last_due_ns_ unchanged).
    d.reordered = true;
    d.due_ns += ms_to_ns(p_.reorder_gap_ms);
  } else if (p_.jitter_fifo) {
    d.due_ns = std::max(d.due_ns, last_due_ns_);
    last_due_ns_ = d.due_ns;
  }
  if (p_.duplicate_pct > 0.0 && uniform() * 100.0 < p_.duplicate_pct) {
    d.duplicate = true;
    d.dup_due_ns = d.due_ns + ms_to_ns(p_.duplicate_gap_ms);
  }
  return d;
}

}  // namespace cellguard::net
