#pragma once
// Parameter tables (config/README.md "Parameter tables"): one table per parameter struct, one
// row per YAML key: the key, the member it sets, its allowed range, unit and meaning. The
// member's initialiser is the default (read from a default-constructed struct), so a key is
// written once: its member in the struct, its row in the table next to it. The table drives
//   - the range checks of the module's validate() (check_table below; consistency rules
//     between keys stay hand-written after it),
//   - the config loader (every row is read from YAML by its type),
//   - the generated key reference config/REFERENCE.md (checked in CI against the code).
// Adding a key: add the member (with its default) and one row; nothing else.
//
//   struct DangerParams { double rho_m{0.8}; ... };
//   inline constexpr Param kDangerRows[] = {
//       number<&DangerParams::rho_m>("danger.rho_m", 0.05, 10.0, "m", "safe detection distance"),
//   };
//   inline constexpr ParamTable kDangerTable{kDangerRows};
//
// Pure (core): constexpr data and function pointers, no heap, no exceptions.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "cellguard/core/status.hpp"
#include "cellguard/core/vec.hpp"

namespace cellguard::core {

// ---- enum names ---------------------------------------------------------------------------------

/// One enum value and its name (YAML, logs, reports).
struct EnumName {
  std::int64_t value;
  const char* name;
};

/// The names of one enum's values: the one table of that enum, used by to_string, parsing,
/// the loader and the reference.
struct EnumNames {
  const EnumName* entries{nullptr};
  std::size_t count{0};

  template <std::size_t N>
  explicit constexpr EnumNames(const EnumName (&e)[N]) noexcept : entries(e), count(N) {}
  /// A part of a name table (n entries from e).
  constexpr EnumNames(const EnumName* e, std::size_t n) noexcept : entries(e), count(n) {}

  /// The name of value v, or `unknown` when v has none.
  [[nodiscard]] constexpr const char* name_of(std::int64_t v, const char* unknown = "unknown") const noexcept {
    for (std::size_t i = 0; i < count; ++i) {
      if (entries[i].value == v) return entries[i].name;
    }
    return unknown;
  }
  /// The value named by the n characters at s; false (out unchanged) for an unknown name.
  constexpr bool parse(const char* s, std::size_t n, std::int64_t& out) const noexcept {
    for (std::size_t i = 0; i < count; ++i) {
      if (same(entries[i].name, s, n)) {
        out = entries[i].value;
        return true;
      }
    }
    return false;
  }
  /// The same for a NUL-terminated name.
  constexpr bool parse(const char* s, std::int64_t& out) const noexcept { return parse(s, length(s), out); }
  [[nodiscard]] constexpr bool contains(std::int64_t v) const noexcept {
    for (std::size_t i = 0; i < count; ++i) {
      if (entries[i].value == v) return true;
    }
    return false;
  }

 private:
  static constexpr std::size_t length(const char* s) noexcept {
    std::size_t n = 0;
    while (s[n] != '\0') ++n;
    return n;
  }
  static constexpr bool same(const char* name, const char* s, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) {
      if (name[i] == '\0' || name[i] != s[i]) return false;
    }
    return name[n] == '\0';
  }
};

/// Typed wrappers: name of an enum value, and parsing into an enum.
template <class E>
[[nodiscard]] constexpr const char* enum_name(const EnumNames& t, E v, const char* unknown = "unknown") noexcept {
  return t.name_of(static_cast<std::int64_t>(v), unknown);
}
template <class E>
constexpr bool parse_enum(const EnumNames& t, const char* s, std::size_t n, E& out) noexcept {
  std::int64_t v = 0;
  if (!t.parse(s, n, v)) return false;
  out = static_cast<E>(v);
  return true;
}
template <class E>
constexpr bool parse_enum(const EnumNames& t, const char* s, E& out) noexcept {
  std::int64_t v = 0;
  if (!t.parse(s, v)) return false;
  out = static_cast<E>(v);
  return true;
}

// ---- rows ---------------------------------------------------------------------------------------

/// How a member is held (and so how its YAML value is read and checked).
enum class ParamType : std::uint8_t {
  kDouble,      ///< double, a YAML number
  kFloat,       ///< float, a YAML number
  kInt32,       ///< int / std::int32_t, a YAML integer
  kUint32,      ///< std::uint32_t, a YAML integer
  kUint64,      ///< std::uint64_t, a YAML integer
  kInt64,       ///< std::int64_t, a YAML integer
  kDurationMs,  ///< std::int64_t nanoseconds, written in YAML as milliseconds (a number)
  kBool,        ///< bool, true | false
  kEnum,        ///< a one-byte enum, one of its names (Param::names)
  kVec3,        ///< core::Vec3, [x, y, z]
  kDoubles,     ///< std::array<double, size>, a list of exactly size numbers
  kDoubleList,  ///< std::array<double, size> with a length member (Param::count): 1..size numbers
  kUint32List,  ///< std::array<std::uint32_t, size> with a length member: 1..size integers
  kText,        ///< std::string (modules above core only)
  kSection,     ///< a nested struct with its own table (Param::section); key is informative
};

inline constexpr std::uint32_t kParamZeroIsOff = 1U << 0;  ///< 0 is allowed below lo (0 = off)
inline constexpr std::uint32_t kParamSharedKey = 1U << 1;  ///< another table reads the same key
inline constexpr std::uint32_t kParamPerAxis = 1U << 2;    ///< kVec3/kDoubles: lo..hi per element

struct ParamTable;

/// One YAML key of a parameter struct (rows are made by the helpers below, not by hand).
struct Param {
  const char* key{nullptr};              ///< full YAML key path, e.g. "danger.rho_m"
  ParamType type{ParamType::kDouble};
  std::uint32_t flags{0};
  void* (*ref)(void* owner) noexcept {nullptr};  ///< the member inside its owner struct
  double lo{-std::numeric_limits<double>::infinity()};  ///< range in YAML units (ms for durations)
  double hi{std::numeric_limits<double>::infinity()};
  const char* unit{""};                  ///< "m", "m/s", "ms", ... ("" for plain numbers)
  const char* doc{""};                   ///< one line for the reference
  const EnumNames* names{nullptr};       ///< kEnum: the enum's names
  const ParamTable* section{nullptr};    ///< kSection: the nested struct's table
  std::uint32_t* (*count)(void* owner) noexcept {nullptr};  ///< lists: the length member
  std::uint32_t size{0};                 ///< arrays: capacity
};

/// A struct's rows, in the order they are checked and documented.
struct ParamTable {
  const Param* rows{nullptr};
  std::size_t count{0};

  template <std::size_t N>
  constexpr ParamTable(const Param (&r)[N]) noexcept : rows(r), count(N) {}  // NOLINT: implicit on purpose
  [[nodiscard]] constexpr const Param* begin() const noexcept { return rows; }
  [[nodiscard]] constexpr const Param* end() const noexcept { return rows + count; }
};

namespace param_detail {

using RefFn = void* (*)(void* owner) noexcept;
using CountFn = std::uint32_t* (*)(void* owner) noexcept;

constexpr Param make(const char* key, ParamType type, RefFn ref, double lo, double hi, const char* unit,
                     const char* doc, const EnumNames* names = nullptr, const ParamTable* section = nullptr,
                     std::uint32_t size = 0, CountFn count = nullptr, std::uint32_t flags = 0) noexcept {
  Param p{};
  p.key = key;
  p.type = type;
  p.flags = flags;
  p.ref = ref;
  p.lo = lo;
  p.hi = hi;
  p.unit = unit;
  p.doc = doc;
  p.names = names;
  p.section = section;
  p.count = count;
  p.size = size;
  return p;
}

template <class M>
struct member;
template <class O, class T>
struct member<T O::*> {
  using owner = O;
  using type = T;
};
template <auto M>
using owner_t = typename member<decltype(M)>::owner;
template <auto M>
using type_t = typename member<decltype(M)>::type;

template <auto M>
void* ref(void* owner) noexcept {
  return &(static_cast<owner_t<M>*>(owner)->*M);
}
template <auto M, std::size_t I>
void* element_ref(void* owner) noexcept {
  return &(static_cast<owner_t<M>*>(owner)->*M)[I];
}
template <auto M, std::size_t I, auto F>
void* element_member_ref(void* owner) noexcept {
  return &((static_cast<owner_t<M>*>(owner)->*M)[I].*F);
}
template <auto C>
std::uint32_t* count_ref(void* owner) noexcept {
  return &(static_cast<owner_t<C>*>(owner)->*C);
}

template <class T>
constexpr ParamType scalar_type() noexcept {
  if constexpr (std::is_same_v<T, double>) {
    return ParamType::kDouble;
  } else if constexpr (std::is_same_v<T, float>) {
    return ParamType::kFloat;
  } else if constexpr (std::is_same_v<T, bool>) {
    return ParamType::kBool;
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return ParamType::kInt32;
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return ParamType::kUint32;
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return ParamType::kUint64;
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return ParamType::kInt64;
  } else if constexpr (std::is_same_v<T, Vec3>) {
    return ParamType::kVec3;
  } else {
    static_assert(sizeof(T) == 0, "number<>: the member must be a number, bool or Vec3");
    return ParamType::kDouble;
  }
}

template <class T>
struct array_size;
template <class T, std::size_t N>
struct array_size<std::array<T, N>> {
  using value = T;
  static constexpr std::size_t kSize = N;
};

}  // namespace param_detail

/// A number, integer, bool or Vec3 member; range [lo, hi] in the member's unit.
template <auto M>
constexpr Param number(const char* key, double lo, double hi, const char* unit, const char* doc,
                       std::uint32_t flags = 0) noexcept {
  return param_detail::make(key, param_detail::scalar_type<param_detail::type_t<M>>(), &param_detail::ref<M>, lo, hi,
                            unit, doc, nullptr, nullptr, 0, nullptr, flags);
}

/// A bool member.
template <auto M>
constexpr Param flag(const char* key, const char* doc) noexcept {
  static_assert(std::is_same_v<param_detail::type_t<M>, bool>, "flag<>: the member must be a bool");
  return param_detail::make(key, ParamType::kBool, &param_detail::ref<M>, 0.0, 1.0, "", doc);
}

/// A std::int64_t nanosecond member written in YAML as milliseconds; range in ms.
template <auto M>
constexpr Param duration_ms(const char* key, double lo_ms, double hi_ms, const char* doc,
                            std::uint32_t flags = 0) noexcept {
  static_assert(std::is_same_v<param_detail::type_t<M>, std::int64_t>, "duration_ms<>: the member must hold ns");
  return param_detail::make(key, ParamType::kDurationMs, &param_detail::ref<M>, lo_ms, hi_ms, "ms", doc, nullptr,
                            nullptr, 0, nullptr, flags);
}

/// A one-byte enum member written as one of its names (names: a named constant, the enum's
/// one name table).
template <auto M>
constexpr Param choice(const char* key, const EnumNames&& names, const char* doc) = delete;
template <auto M>
constexpr Param choice(const char* key, const EnumNames& names, const char* doc) noexcept {
  static_assert(std::is_enum_v<param_detail::type_t<M>> && sizeof(param_detail::type_t<M>) == 1,
                "choice<>: the member must be a one-byte enum");
  return param_detail::make(key, ParamType::kEnum, &param_detail::ref<M>, 0.0, 0.0, "", doc, &names);
}

/// A std::array<double, N> member written as exactly N numbers, each in [lo, hi].
template <auto M>
constexpr Param numbers(const char* key, double lo, double hi, const char* unit, const char* doc) noexcept {
  using A = param_detail::array_size<param_detail::type_t<M>>;
  static_assert(std::is_same_v<typename A::value, double>, "numbers<>: the member must be std::array<double, N>");
  return param_detail::make(key, ParamType::kDoubles, &param_detail::ref<M>, lo, hi, unit, doc, nullptr, nullptr,
                            static_cast<std::uint32_t>(A::kSize), nullptr, kParamPerAxis);
}

/// A std::array<double or std::uint32_t, N> member written as 1..N values; its length lives in
/// the std::uint32_t member C (shared by lists that must have the same length).
template <auto M, auto C>
constexpr Param list(const char* key, double lo, double hi, const char* unit, const char* doc) noexcept {
  using A = param_detail::array_size<param_detail::type_t<M>>;
  static_assert(std::is_same_v<param_detail::type_t<C>, std::uint32_t>, "list<>: the length member is a uint32");
  constexpr ParamType kType =
      std::is_same_v<typename A::value, double> ? ParamType::kDoubleList : ParamType::kUint32List;
  static_assert(std::is_same_v<typename A::value, double> || std::is_same_v<typename A::value, std::uint32_t>,
                "list<>: the member must be std::array<double or std::uint32_t, N>");
  return param_detail::make(key, kType, &param_detail::ref<M>, lo, hi, unit, doc, nullptr, nullptr,
                            static_cast<std::uint32_t>(A::kSize), &param_detail::count_ref<C>, kParamPerAxis);
}

/// A std::string member (text; no range). Only in modules above core.
template <auto M>
constexpr Param text(const char* key, const char* doc) noexcept {
  return param_detail::make(key, ParamType::kText, &param_detail::ref<M>, 0.0, 0.0, "", doc);
}

/// A nested struct member with its own table.
template <auto M>
constexpr Param section(const char* key, const ParamTable& table) noexcept {
  return param_detail::make(key, ParamType::kSection, &param_detail::ref<M>, 0.0, 0.0, "", "", nullptr, &table);
}

/// Element I of a std::array member of structs, with its own table.
template <auto M, std::size_t I>
constexpr Param section_at(const char* key, const ParamTable& table) noexcept {
  return param_detail::make(key, ParamType::kSection, &param_detail::element_ref<M, I>, 0.0, 0.0, "", "", nullptr,
                            &table);
}

/// Member F of element I of a std::array member M (e.g. streams[kCamera].max_age_ns).
template <auto M, std::size_t I, auto F>
constexpr Param element(Param shape) noexcept {
  shape.ref = &param_detail::element_member_ref<M, I, F>;
  return shape;
}

// ---- walking and checking -----------------------------------------------------------------------

/// The member of row r in owner (typed access for the loader and the reference).
template <class T>
[[nodiscard]] T& param_value(const Param& r, void* owner) noexcept {
  return *static_cast<T*>(r.ref(owner));
}

/// Calls f(row, owner) for every leaf row of t (sections are entered), in table order.
template <class F>
void for_each_param(const ParamTable& t, void* owner, F&& f) {
  for (const Param& r : t) {
    if (r.type == ParamType::kSection) {
      for_each_param(*r.section, r.ref(owner), f);
    } else {
      f(r, owner);
    }
  }
}

/// The value of a numeric leaf row as a double in YAML units (durations in ms); false for rows
/// that are not single numbers (bool, enum, Vec3, arrays, text).
bool param_number(const Param& r, const void* owner, double& out) noexcept;

/// Range check of every row of t on owner (sections entered): finite numbers, values in
/// [lo, hi] (0 also for kParamZeroIsOff), enum values with a name. Returns the first problem
/// with the row's key as field; reasons are generic (the loader words them from the row).
[[nodiscard]] Status check_table(const ParamTable& t, const void* owner) noexcept;

/// The row with this key in t (sections searched), or nullptr.
[[nodiscard]] const Param* find_param(const ParamTable& t, const char* key) noexcept;

/// Reasons check_table() gives (static strings; the loader recognises them).
inline constexpr const char* kReasonNotFinite = "must be a finite number";
inline constexpr const char* kReasonOutOfRange = "is outside its range (config/REFERENCE.md)";
inline constexpr const char* kReasonNoName = "is not one of its names";

}  // namespace cellguard::core
