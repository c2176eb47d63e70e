// config/REFERENCE.md from the parameter tables: every key, its type, default (the member's
// initialiser), range, unit, meaning, and the value the shipped cell.yaml gives it.
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "cellguard/config/config.hpp"

namespace cellguard::config {

namespace {

using core::Param;
using core::ParamType;

std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

std::string type_of(const Param& r) {
  switch (r.type) {
    case ParamType::kDouble:
    case ParamType::kFloat: return "number";
    case ParamType::kInt32:
    case ParamType::kUint32:
    case ParamType::kUint64:
    case ParamType::kInt64: return "integer";
    case ParamType::kDurationMs: return "duration";
    case ParamType::kBool: return "bool";
    case ParamType::kEnum: {
      std::string s;
      for (std::size_t i = 0; i < r.names->count; ++i) s += (i == 0 ? "" : " \\| ") + std::string(r.names->entries[i].name);
      return s;
    }
    case ParamType::kVec3: return "[x, y, z]";
    case ParamType::kDoubles: return std::to_string(r.size) + " numbers";
    case ParamType::kDoubleList: return "1.." + std::to_string(r.size) + " numbers";
    case ParamType::kUint32List: return "1.." + std::to_string(r.size) + " integers";
    case ParamType::kText: return "text";
    case ParamType::kSection: return "";
  }
  return "";
}

std::string range_of(const Param& r) {
  switch (r.type) {
    case ParamType::kBool:
    case ParamType::kEnum:
    case ParamType::kText:
    case ParamType::kSection: return "";
    default: break;
  }
  std::string range;
  if (r.lo == r.hi) {
    range = num(r.lo);
  } else if (std::isinf(r.hi) && std::isinf(r.lo)) {
    range = "any";
  } else if (std::isinf(r.hi)) {
    range.append(">= ").append(num(r.lo));
  } else {
    range.append("[").append(num(r.lo)).append(", ").append(num(r.hi)).append("]");
  }
  if ((r.flags & core::kParamPerAxis) != 0U) range += " each";
  if ((r.flags & core::kParamZeroIsOff) != 0U) range.insert(0, std::string_view{"0 (off) or "});
  return range;
}

std::string value_of(const Param& r, void* owner) {
  double v = 0.0;
  if (core::param_number(r, owner, v)) return num(v);
  switch (r.type) {
    case ParamType::kBool: return core::param_value<bool>(r, owner) ? "true" : "false";
    case ParamType::kEnum:
      return r.names->name_of(static_cast<std::int64_t>(core::param_value<std::uint8_t>(r, owner)));
    case ParamType::kVec3: {
      const core::Vec3& p = core::param_value<core::Vec3>(r, owner);
      std::string s{"["};
      s.append(num(p.x)).append(", ").append(num(p.y)).append(", ").append(num(p.z)).append("]");
      return s;
    }
    case ParamType::kDoubles:
    case ParamType::kDoubleList:
    case ParamType::kUint32List: {
      const std::uint32_t n = r.count != nullptr ? *r.count(owner) : r.size;
      std::string s = "[";
      for (std::uint32_t i = 0; i < n; ++i) {
        const double x = r.type == ParamType::kUint32List ? static_cast<const std::uint32_t*>(r.ref(owner))[i]
                                                          : static_cast<const double*>(r.ref(owner))[i];
        s += (i == 0 ? "" : ", ") + num(x);
      }
      return s + "]";
    }
    case ParamType::kText: return "\"" + core::param_value<std::string>(r, owner) + "\"";
    default: return "";
  }
}

struct Row {
  const Param* param;
  std::string default_value;
  std::string shipped_value;
};

}  // namespace

std::string reference_markdown() {
  CellConfig defaults;
  std::vector<Row> rows;
  core::for_each_param(kCellTable, &defaults, [&](const Param& r, void* owner) {
    rows.push_back({&r, value_of(r, owner), ""});
  });
  const LoadResult shipped = load_default();
  if (shipped.ok()) {
    CellConfig c = *shipped.config;
    // The PKI paths as the file writes them, not resolved against this build's folder.
    const std::string dir = std::string(default_config_dir()) + "/";
    link::SecurityParams& sp = c.link.security;
    for (std::string* f : {&sp.identity_ca, &sp.permissions_ca, &sp.governance, &sp.identity_certificate,
                           &sp.private_key, &sp.permissions}) {
      if (f->rfind(dir, 0) == 0) f->erase(0, dir.size());
    }
    std::size_t i = 0;
    core::for_each_param(kCellTable, &c, [&](const Param& r, void* owner) { rows[i++].shipped_value = value_of(r, owner); });
  }

  std::ostringstream o;
  o << "# Cell configuration keys\n\n"
       "Generated from the parameter tables in the code (`cellguard check-config --print-reference`);\n"
       "a test fails when this file and the code differ. Each table sits next to its struct:\n"
       "`core/params.hpp`, `rt/params.hpp`, `drivers/camera/.../params.hpp`, `drivers/kinect/.../params.hpp`,\n"
       "`drivers/dds/.../params.hpp`, `drivers/robot/.../params.hpp`, `config/config.hpp`. How to add a\n"
       "key: `config/README.md` \"Parameter tables\".\n\n"
       "Durations are written in milliseconds. *default* is the code's value when the key is\n"
       "left out; *cell.yaml* is the value of the shipped default cell (`config/cell.yaml`) where it\n"
       "differs from the default. Ranges are checked when the file is read (`file:line:column: key:\n"
       "reason`); rules between keys are listed in each module's README.\n";
  std::set<std::string> done;
  std::string section;
  for (const Row& row : rows) {
    const Param& r = *row.param;
    if (!done.insert(r.key).second) continue;  // a key two tables read (loop.period_ms)
    const std::string key = r.key;
    const std::string top = key.substr(0, key.find('.'));
    if (top != section) {
      section = top;
      o << "\n## " << section << "\n\n| key | type | default | range | unit | cell.yaml | meaning |\n"
        << "| --- | --- | --- | --- | --- | --- | --- |\n";
    }
    const std::string in_cell = row.shipped_value == row.default_value ? "" : row.shipped_value;
    const std::string doc = r.doc;
    o << "| `" << key << "` | " << type_of(r) << " | " << escape(row.default_value) << " | " << range_of(r) << " | "
      << r.unit << " | " << escape(in_cell) << " | " << escape(doc) << " |\n";
  }
  return o.str();
}

}  // namespace cellguard::config
