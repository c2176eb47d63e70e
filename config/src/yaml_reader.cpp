#include "cellguard/config/yaml_reader.hpp"

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <limits>

namespace cellguard::config::yaml {

Position position(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.is_null()) return {};
  return {m.line + 1, m.column + 1};
}

Position Context::position_of(const std::string& path) const {
  std::string p = path;
  while (true) {
    if (const auto it = positions.find(p); it != positions.end()) return it->second;
    const auto dot = p.rfind('.');
    if (dot == std::string::npos) break;
    p.resize(dot);
  }
  return {1, 1};
}

Section::Section(Context& ctx, const YAML::Node& node, std::string path, Position at)
    : ctx_(ctx), path_(std::move(path)), at_(at) {
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsMap()) {
    ctx_.error(position(node), path_.empty() ? std::string("(document)") : path_, "must be a mapping of keys to values");
    return;
  }
  is_map_ = true;
  std::set<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    const Position kp = position(kv.first);
    // An empty key (`"": 1`, a bare tag) has no name to report or to ask for, and a key with a
    // control character (a quoted `'\0...'`) none that prints (both found by fuzzing).
    const bool unprintable =
        std::any_of(key.begin(), key.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; });
    if (!kv.first.IsScalar() || key.empty() || unprintable) {
      ctx_.error(kp, path_of("?"), "keys must be plain names");
      continue;
    }
    if (!seen.insert(key).second) {
      ctx_.error(kp, path_of(key.c_str()), "duplicate key");
      continue;
    }
    values_.emplace_back(key, kv.second);
    key_positions_.push_back(kp);
    ctx_.positions[path_of(key.c_str())] = position(kv.second).line > 0 ? position(kv.second) : kp;
  }
}

Section::~Section() {
  for (std::size_t i = 0; i < values_.size(); ++i) {
    if (asked_.count(values_[i].first) == 0) {
      ctx_.error(key_positions_[i], path_of(values_[i].first.c_str()), "unknown key");
    }
  }
}

std::string Section::path_of(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }

bool Section::present(const char* key) const {
  for (const auto& kv : values_) {
    if (kv.first == key) return true;
  }
  return false;
}

const YAML::Node* Section::find(const char* key) {
  asked_.insert(key);
  for (const auto& kv : values_) {
    if (kv.first == key) return &kv.second;
  }
  return nullptr;
}

bool Section::scalar(const char* key, const YAML::Node*& n) {
  n = find(key);
  if (n == nullptr) return false;
  if (!n->IsScalar()) {
    ctx_.error(position(*n), path_of(key), "must be a single value, not a list or mapping");
    return false;
  }
  return true;
}

namespace {
bool parse_double(const YAML::Node& n, double& v) {
  // A quoted scalar is a string, never a number.
  if (n.Tag() == "!") return false;
  try {
    v = n.as<double>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}
bool parse_int(const YAML::Node& n, std::int64_t& v) {
  if (n.Tag() == "!") return false;
  try {
    v = n.as<std::int64_t>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}
}  // namespace

void Section::number(const char* key, double& out) {
  const YAML::Node* n = nullptr;
  if (!scalar(key, n)) return;
  double v = 0.0;
  if (!parse_double(*n, v)) {
    ctx_.error(position(*n), path_of(key), "must be a number, got '" + n->Scalar() + "'");
    return;
  }
  if (!std::isfinite(v)) {
    ctx_.error(position(*n), path_of(key), "must be a finite number");
    return;
  }
  out = v;
}

void Section::number(const char* key, double& out, double lo, double hi) {
  double v = out;
  const std::size_t before = ctx_.errors.size();
  number(key, v);
  if (ctx_.errors.size() != before || !present(key)) return;
  if (v < lo || v > hi) {
    char b[160];
    std::snprintf(b, sizeof b, "must be in [%g, %g], got %g", lo, hi, v);
    ctx_.error(ctx_.position_of(path_of(key)), path_of(key), b);
    return;
  }
  out = v;
}

void Section::error(const char* key, const std::string& reason) {
  for (std::size_t i = 0; i < values_.size(); ++i) {
    if (values_[i].first == key) {
      const Position p = position(values_[i].second);
      ctx_.error(p.line > 0 ? p : key_positions_[i], path_of(key), reason);
      return;
    }
  }
  ctx_.error(at_, path_of(key), reason);
}

void Section::number(const char* key, float& out) {
  double v = static_cast<double>(out);
  const std::size_t before = ctx_.errors.size();
  number(key, v);
  if (ctx_.errors.size() != before) return;
  if (std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    ctx_.error(ctx_.position_of(path_of(key)), path_of(key), "out of range for a single-precision number");
    return;
  }
  out = static_cast<float>(v);
}

void Section::integer(const char* key, std::int64_t& out, std::int64_t lo, std::int64_t hi) {
  const YAML::Node* n = nullptr;
  if (!scalar(key, n)) return;
  std::int64_t v = 0;
  if (!parse_int(*n, v)) {
    ctx_.error(position(*n), path_of(key), "must be an integer, got '" + n->Scalar() + "'");
    return;
  }
  if (v < lo || v > hi) {
    ctx_.error(position(*n), path_of(key),
               "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return;
  }
  out = v;
}

void Section::integer(const char* key, int& out, int lo, int hi) {
  std::int64_t v = out;
  const std::size_t before = ctx_.errors.size();
  integer(key, v, lo, hi);
  if (ctx_.errors.size() == before) out = static_cast<int>(v);
}

void Section::integer(const char* key, std::uint32_t& out) {
  std::int64_t v = out;
  const std::size_t before = ctx_.errors.size();
  integer(key, v, 0, std::numeric_limits<std::uint32_t>::max());
  if (ctx_.errors.size() == before) out = static_cast<std::uint32_t>(v);
}

void Section::integer(const char* key, std::uint64_t& out) {
  std::int64_t v = static_cast<std::int64_t>(out);
  const std::size_t before = ctx_.errors.size();
  integer(key, v, 0, std::numeric_limits<std::int64_t>::max());
  if (ctx_.errors.size() == before) out = static_cast<std::uint64_t>(v);
}

void Section::boolean(const char* key, bool& out) {
  const YAML::Node* n = nullptr;
  if (!scalar(key, n)) return;
  // YAML 1.2 core schema: only true / false (yes/no/on/off are strings there).
  const std::string& s = n->Scalar();
  if (n->Tag() != "!" && (s == "true" || s == "True" || s == "TRUE")) {
    out = true;
  } else if (n->Tag() != "!" && (s == "false" || s == "False" || s == "FALSE")) {
    out = false;
  } else {
    ctx_.error(position(*n), path_of(key), "must be true or false, got '" + s + "'");
  }
}

void Section::text(const char* key, std::string& out) {
  const YAML::Node* n = nullptr;
  if (!scalar(key, n)) return;
  out = n->Scalar();
}

void Section::millis(const char* key, std::int64_t& out_ns) {
  double ms = static_cast<double>(out_ns) / 1e6;
  const std::size_t before = ctx_.errors.size();
  number(key, ms);
  if (ctx_.errors.size() != before) return;
  // Beyond ~100 days in ms the nanosecond value would not be meaningful; stop overflow early.
  if (std::fabs(ms) > 1e10) {
    ctx_.error(ctx_.position_of(path_of(key)), path_of(key), "duration out of range");
    return;
  }
  out_ns = static_cast<std::int64_t>(std::llround(ms * 1e6));
}

void Section::numbers_impl(const char* key, double* out, std::size_t n, std::uint32_t* count) {
  const YAML::Node* node = find(key);
  if (node == nullptr) return;
  if (!node->IsSequence()) {
    ctx_.error(position(*node), path_of(key), "must be a list of numbers");
    return;
  }
  const std::size_t len = node->size();
  if (count == nullptr ? len != n : (len == 0 || len > n)) {
    ctx_.error(position(*node), path_of(key),
               count == nullptr ? "must have exactly " + std::to_string(n) + " numbers"
                                : "must have 1 to " + std::to_string(n) + " numbers");
    return;
  }
  std::vector<double> tmp(len);
  for (std::size_t i = 0; i < len; ++i) {
    const YAML::Node e = (*node)[i];
    if (!e.IsScalar() || !parse_double(e, tmp[i]) || !std::isfinite(tmp[i])) {
      ctx_.error(position(e), path_of(key) + "[" + std::to_string(i) + "]", "must be a finite number");
      return;
    }
  }
  for (std::size_t i = 0; i < len; ++i) out[i] = tmp[i];
  if (count != nullptr) *count = static_cast<std::uint32_t>(len);
}

void Section::uintegers(const char* key, std::uint32_t* out, std::size_t n, std::uint32_t* count) {
  const YAML::Node* node = find(key);
  if (node == nullptr) return;
  if (!node->IsSequence() || node->size() == 0 || node->size() > n) {
    ctx_.error(position(*node), path_of(key), "must be a list of 1 to " + std::to_string(n) + " integers");
    return;
  }
  std::vector<std::uint32_t> tmp(node->size());
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node e = (*node)[i];
    std::int64_t v = 0;
    if (!e.IsScalar() || !parse_int(e, v) || v < 0 || v > std::numeric_limits<std::uint32_t>::max()) {
      ctx_.error(position(e), path_of(key) + "[" + std::to_string(i) + "]", "must be a non-negative integer");
      return;
    }
    tmp[i] = static_cast<std::uint32_t>(v);
  }
  for (std::size_t i = 0; i < tmp.size(); ++i) out[i] = tmp[i];
  if (count != nullptr) *count = static_cast<std::uint32_t>(tmp.size());
}

void Section::vec3(const char* key, core::Vec3& out) {
  std::array<double, 3> a{out.x, out.y, out.z};
  const std::size_t before = ctx_.errors.size();
  numbers(key, a);
  if (ctx_.errors.size() == before) out = {a[0], a[1], a[2]};
}

bool Section::choice(const char* key, const std::vector<std::string>& names, std::size_t& index) {
  const YAML::Node* n = nullptr;
  if (!scalar(key, n)) return false;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (n->Scalar() == names[i]) {
      index = i;
      return true;
    }
  }
  std::string list;
  for (const auto& s : names) list += (list.empty() ? "" : ", ") + s;
  ctx_.error(position(*n), path_of(key), "must be one of: " + list + "; got '" + n->Scalar() + "'");
  return false;
}

YAML::Node Section::child(const char* key) {
  const YAML::Node* n = find(key);
  return n == nullptr ? YAML::Node() : *n;
}

Position Section::child_position(const char* key) const {
  return ctx_.position_of(path_of(key));
}

}  // namespace cellguard::config::yaml
