#include "cellguard/core/param_table.hpp"

namespace cellguard::core {

namespace {

constexpr double kNsPerMs = 1e6;

bool same(const char* a, const char* b) noexcept {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

bool in_range(const Param& r, double v) noexcept {
  if ((r.flags & kParamZeroIsOff) != 0U && v == 0.0) return true;
  return v >= r.lo && v <= r.hi;
}

Status out_of_range(const Param& r) noexcept { return Status::error(StatusCode::kOutOfRange, r.key, kReasonOutOfRange); }
Status not_finite(const Param& r) noexcept { return Status::error(StatusCode::kNonFinite, r.key, kReasonNotFinite); }

Status check_values(const Param& r, const double* v, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return not_finite(r);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!in_range(r, v[i])) return out_of_range(r);
  }
  return Status::success();
}

Status check_row(const Param& r, void* owner) noexcept {
  double v = 0.0;
  if (param_number(r, owner, v)) {
    if (!std::isfinite(v)) return not_finite(r);
    return in_range(r, v) ? Status::success() : out_of_range(r);
  }
  switch (r.type) {
    case ParamType::kEnum: {
      const auto raw = static_cast<std::int64_t>(*static_cast<const std::uint8_t*>(r.ref(owner)));
      return r.names->contains(raw) ? Status::success()
                                    : Status::error(StatusCode::kOutOfRange, r.key, kReasonNoName);
    }
    case ParamType::kVec3: {
      const Vec3& p = param_value<Vec3>(r, owner);
      const double xyz[3] = {p.x, p.y, p.z};
      return check_values(r, xyz, 3);
    }
    case ParamType::kDoubles:
      return check_values(r, static_cast<const double*>(r.ref(owner)), r.size);
    case ParamType::kDoubleList:
    case ParamType::kUint32List: {
      const std::uint32_t n = *r.count(owner);
      if (n < 1 || n > r.size) return out_of_range(r);
      if (r.type == ParamType::kUint32List) {
        const auto* u = static_cast<const std::uint32_t*>(r.ref(owner));
        for (std::uint32_t i = 0; i < n; ++i) {
          if (!in_range(r, static_cast<double>(u[i]))) return out_of_range(r);
        }
        return Status::success();
      }
      return check_values(r, static_cast<const double*>(r.ref(owner)), n);
    }
    default:
      return Status::success();  // bool, text: every value is allowed
  }
}

}  // namespace

bool param_number(const Param& r, const void* owner_c, double& out) noexcept {
  void* owner = const_cast<void*>(owner_c);  // read only
  switch (r.type) {
    case ParamType::kDouble: out = param_value<double>(r, owner); return true;
    case ParamType::kFloat: out = static_cast<double>(param_value<float>(r, owner)); return true;
    case ParamType::kInt32: out = static_cast<double>(param_value<std::int32_t>(r, owner)); return true;
    case ParamType::kUint32: out = static_cast<double>(param_value<std::uint32_t>(r, owner)); return true;
    case ParamType::kUint64: out = static_cast<double>(param_value<std::uint64_t>(r, owner)); return true;
    case ParamType::kInt64: out = static_cast<double>(param_value<std::int64_t>(r, owner)); return true;
    case ParamType::kDurationMs:
      out = static_cast<double>(param_value<std::int64_t>(r, owner)) / kNsPerMs;
      return true;
    default: return false;
  }
}

Status check_table(const ParamTable& t, const void* owner_c) noexcept {
  void* owner = const_cast<void*>(owner_c);  // read only
  for (const Param& r : t) {
    const Status s = r.type == ParamType::kSection ? check_table(*r.section, r.ref(owner)) : check_row(r, owner);
    if (!s.ok()) return s;
  }
  return Status::success();
}

const Param* find_param(const ParamTable& t, const char* key) noexcept {
  for (const Param& r : t) {
    if (r.type == ParamType::kSection) {
      if (const Param* p = find_param(*r.section, key)) return p;
    } else if (same(r.key, key)) {
      return &r;
    }
  }
  return nullptr;
}

}  // namespace cellguard::core
