#pragma once
// The strict YAML reader of the tree (cell files, HIL scenario files): over a yaml-cpp tree,
// every key read is remembered with its position; keys nobody asked for are reported as
// unknown, duplicates as duplicates, every type error with its position (file:line:column:
// key: reason, 1-based). Numbers must be unquoted numbers, booleans only true/false (YAML 1.2),
// non-finite numbers are rejected. Not real-time (start-up, tools).
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cellguard/config/config.hpp"
#include "cellguard/core/param_table.hpp"
#include "cellguard/core/vec.hpp"

namespace cellguard::config::yaml {

struct Position {
  int line{0};
  int column{0};
};

/// Shared state of one load: file name, the errors found, and where each key path was seen.
struct Context {
  std::string file;
  std::vector<ConfigError> errors;
  std::map<std::string, Position> positions;  // key path -> position of its value

  void error(const Position& at, const std::string& key, const std::string& reason) {
    errors.push_back(ConfigError{file, at.line, at.column, key, reason});
  }
  /// Position of a key path, or of its nearest ancestor that was seen, or 1:1.
  [[nodiscard]] Position position_of(const std::string& path) const;
};

Position position(const YAML::Node& n);

/// One YAML mapping under a key path ("" for the root).
class Section {
 public:
  Section(Context& ctx, const YAML::Node& node, std::string path, Position at);
  Section(const Section&) = delete;
  Section& operator=(const Section&) = delete;
  /// Reports the keys that were never asked for.
  ~Section();

  [[nodiscard]] bool present(const char* key) const;
  [[nodiscard]] std::string path_of(const char* key) const;

  void number(const char* key, double& out);
  void number(const char* key, float& out);
  /// A number in [lo, hi] ("must be in [lo, hi], got v" otherwise); out unchanged on error.
  void number(const char* key, double& out, double lo, double hi);
  void integer(const char* key, std::int64_t& out, std::int64_t lo, std::int64_t hi);
  void integer(const char* key, int& out, int lo, int hi);
  void integer(const char* key, std::uint32_t& out);
  void integer(const char* key, std::uint64_t& out);
  void boolean(const char* key, bool& out);
  void text(const char* key, std::string& out);
  /// Duration written in milliseconds (number), stored in nanoseconds.
  void millis(const char* key, std::int64_t& out_ns);
  /// [x, y, z]
  void vec3(const char* key, core::Vec3& out);
  /// A list of exactly N numbers (or up to N when count != nullptr: then *count = length).
  template <std::size_t N>
  void numbers(const char* key, std::array<double, N>& out, std::uint32_t* count = nullptr) {
    numbers_impl(key, out.data(), N, count);
  }
  /// A list of exactly n numbers into out (or 1..n when count != nullptr: then *count = length).
  void numbers_into(const char* key, double* out, std::size_t n, std::uint32_t* count) {
    numbers_impl(key, out, n, count);
  }
  void uintegers(const char* key, std::uint32_t* out, std::size_t n, std::uint32_t* count);
  /// A string from a fixed set; on success `index` is its position in names.
  bool choice(const char* key, const std::vector<std::string>& names, std::size_t& index);
  /// An enum value by its name (the enum's one name table).
  template <class E>
  bool choice(const char* key, const core::EnumNames& names, E& out) {
    std::vector<std::string> list;
    for (std::size_t i = 0; i < names.count; ++i) list.emplace_back(names.entries[i].name);
    std::size_t index = 0;
    if (!choice(key, list, index)) return false;
    out = static_cast<E>(names.entries[index].value);
    return true;
  }
  /// Marks key as read (a key handled without the typed readers, or one that is allowed only
  /// in some combinations and reported by the caller).
  void take(const char* key) { (void)find(key); }
  /// Reports an error at key's value (or at this section when the key is absent).
  void error(const char* key, const std::string& reason);
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] Position where() const { return at_; }
  /// A nested mapping (empty when absent).
  [[nodiscard]] YAML::Node child(const char* key);
  [[nodiscard]] Position child_position(const char* key) const;
  [[nodiscard]] Context& context() { return ctx_; }

 private:
  const YAML::Node* find(const char* key);
  bool scalar(const char* key, const YAML::Node*& n);
  void numbers_impl(const char* key, double* out, std::size_t n, std::uint32_t* count);

  Context& ctx_;
  std::string path_;
  Position at_;
  bool is_map_{false};
  std::vector<std::pair<std::string, YAML::Node>> values_;
  std::vector<Position> key_positions_;
  std::set<std::string> asked_;
};

}  // namespace cellguard::config::yaml
