#include "filestorage_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace cellguard::config::filestorage {

namespace {

using Node = Document::Node;
bool add_field(Node& map, std::string name, Node node, std::string& error) {
  for (const auto& n : map.field_names) {
    if (n == name) {
      error = name + ": given twice";
      return false;
    }
  }
  map.field_names.push_back(std::move(name));
  map.field_values.push_back(std::move(node));
  return true;
}

// --- YAML and JSON (yaml-cpp) -----------------------------------------------------------------

std::string yaml_where(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? std::string() : "line " + std::to_string(m.line + 1) + ": ";
}

Node yaml_scalar(const YAML::Node& n) {
  Node s;
  s.scalar = true;
  s.quoted = n.Tag() == "!";
  s.text = n.Scalar();
  return s;
}

/// An entry's value: a scalar, a list of scalars, or a map of those (one level: a matrix).
bool yaml_value(const YAML::Node& n, bool top, Node& out, std::string& error) {
  if (n.IsScalar()) {
    out = yaml_scalar(n);
    return true;
  }
  if (n.IsSequence()) {
    out.list = true;
    for (const auto& item : n) {
      if (!item.IsScalar()) return true;  // a list of lists: not a scalar list, never read
      out.quoted_items = out.quoted_items || item.Tag() == "!";
      out.items.push_back(item.Scalar());
    }
    return true;
  }
  if (n.IsMap() && top) {
    out.map = true;
    if (n.Tag() == "tag:yaml.org,2002:opencv-matrix") out.type_id = "opencv-matrix";
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) {
        error = yaml_where(kv.first) + "keys must be plain names";
        return false;
      }
      Node field;
      if (!yaml_value(kv.second, false, field, error)) return false;
      if (kv.first.Scalar() == "type_id" && field.scalar) out.type_id = field.text;
      if (!add_field(out, kv.first.Scalar(), std::move(field), error)) {
        error = yaml_where(kv.first) + error;
        return false;
      }
    }
  }
  return true;  // a deeper map or a null: neither scalar nor matrix
}

bool parse_yaml(std::string_view bytes, Node& out, std::string& error) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(bytes));
  } catch (const YAML::Exception& e) {
    error = std::string("not a FileStorage YAML/JSON document: ") + e.what();
    return false;
  }
  if (!root.IsMap()) {
    error = "the file's top level is not a mapping of named entries";
    return false;
  }
  for (const auto& kv : root) {
    if (!kv.first.IsScalar() || kv.first.Scalar().empty()) {
      error = yaml_where(kv.first) + "entry names must be plain names";
      return false;
    }
    Node value;
    if (!yaml_value(kv.second, true, value, error)) return false;
    if (!add_field(out, kv.first.Scalar(), std::move(value), error)) {
      error = yaml_where(kv.first) + error;
      return false;
    }
  }
  return true;
}

// --- XML (the shape cv::FileStorage writes) ------------------------------------------------------

class XmlReader {
 public:
  explicit XmlReader(std::string_view s) : s_(s) {}

  bool parse(Node& out, std::string& error) {
    skip_misc();
    if (starts("<?xml")) {
      if (!skip_past("?>")) return fail("unterminated <?xml ...?> declaration", error);
    }
    skip_misc();
    std::string root;
    bool empty = false;
    if (!open_tag(root, nullptr, empty, error)) return false;
    if (root != "opencv_storage") return fail("the root element must be <opencv_storage>, not <" + root + ">", error);
    if (!empty) {
      while (true) {
        skip_misc();
        if (starts("</")) break;
        std::string name;
        Node node;
        if (!element(name, node, 1, error)) return false;
        if (!add_field(out, name, std::move(node), error)) return fail(error, error);
      }
      if (!close_tag(root, error)) return false;
    }
    skip_misc();
    if (pos_ != s_.size()) return fail("content after </opencv_storage>", error);
    return true;
  }

 private:
  bool fail(const std::string& why, std::string& error) const {
    error = "line " + std::to_string(line()) + ": " + why;
    return false;
  }
  [[nodiscard]] int line() const {
    int n = 1;
    for (std::size_t i = 0; i < pos_ && i < s_.size(); ++i) n += s_[i] == '\n' ? 1 : 0;
    return n;
  }
  [[nodiscard]] bool starts(std::string_view t) const { return s_.substr(pos_, t.size()) == t; }
  bool skip_past(std::string_view t) {
    const auto at = s_.find(t, pos_);
    if (at == std::string_view::npos) return false;
    pos_ = at + t.size();
    return true;
  }
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void skip_space() {
    while (pos_ < s_.size() && space(s_[pos_])) ++pos_;
  }
  /// White space and comments.
  void skip_misc() {
    while (true) {
      skip_space();
      if (!starts("<!--")) return;
      if (!skip_past("-->")) {
        pos_ = s_.size();
        return;
      }
    }
  }
  static bool name_char(char c, bool first) {
    const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    return first ? alpha : alpha || (c >= '0' && c <= '9') || c == '-' || c == '.';
  }
  bool name(std::string& out, std::string& error) {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && name_char(s_[pos_], pos_ == start)) ++pos_;
    if (pos_ == start) return fail("expected an element or attribute name", error);
    out.assign(s_.substr(start, pos_ - start));
    return true;
  }
  /// `<name attr="v" ...>` or `<name .../>`; the type_id attribute goes to *type_id.
  bool open_tag(std::string& tag, std::string* type_id, bool& empty, std::string& error) {
    if (!starts("<") || starts("</") || starts("<!") || starts("<?")) return fail("expected an element", error);
    ++pos_;
    if (!name(tag, error)) return false;
    while (true) {
      skip_space();
      if (starts("/>")) {
        pos_ += 2;
        empty = true;
        return true;
      }
      if (starts(">")) {
        ++pos_;
        empty = false;
        return true;
      }
      std::string attr;
      if (!name(attr, error)) return false;
      skip_space();
      if (!starts("=")) return fail("attribute " + attr + " without a value", error);
      ++pos_;
      skip_space();
      if (!starts("\"")) return fail("attribute " + attr + ": value must be in double quotes", error);
      const auto end = s_.find('"', pos_ + 1);
      if (end == std::string_view::npos) return fail("unterminated attribute value", error);
      const std::string_view value = s_.substr(pos_ + 1, end - pos_ - 1);
      if (value.find_first_of("<&") != std::string_view::npos) return fail("attribute " + attr + ": '<' or '&' in its value", error);
      if (attr == "type_id" && type_id != nullptr) type_id->assign(value);
      pos_ = end + 1;
    }
  }
  bool close_tag(const std::string& tag, std::string& error) {
    const std::string want = "</" + tag;
    if (!starts(want)) return fail("expected </" + tag + ">", error);
    pos_ += want.size();
    skip_space();
    if (!starts(">")) return fail("expected </" + tag + ">", error);
    ++pos_;
    return true;
  }
  /// Text up to the next '<' (no entities: cv::FileStorage writes none into numbers or names).
  bool text(std::string& out, std::string& error) {
    const auto end = s_.find('<', pos_);
    if (end == std::string_view::npos) return fail("unterminated element", error);
    const std::string_view t = s_.substr(pos_, end - pos_);
    if (t.find('&') != std::string_view::npos) return fail("XML entities (&...;) are not supported", error);
    pos_ = end;
    std::size_t a = 0;
    std::size_t b = t.size();
    while (a < b && space(t[a])) ++a;
    while (b > a && space(t[b - 1])) --b;
    out.assign(t.substr(a, b - a));
    return true;
  }
  /// An entry (depth 1: a scalar or a map of scalar fields) or a field (depth 2: a scalar).
  bool element(std::string& tag, Node& node, int depth, std::string& error) {
    bool empty = false;
    if (!open_tag(tag, &node.type_id, empty, error)) return false;
    if (empty) return true;
    const std::size_t content = pos_;
    skip_misc();
    if (starts("<") && !starts("</")) {
      if (depth >= 2) return fail(tag + ": elements nested deeper than a matrix's fields", error);
      node.map = true;
      while (true) {
        skip_misc();
        if (starts("</")) break;
        std::string field_name;
        Node field;
        if (!element(field_name, field, depth + 1, error)) return false;
        if (field_name == "data" && field.scalar) {  // XML writes a matrix's data as spaced numbers
          field.list = true;
          field.scalar = false;
          std::size_t i = 0;
          const std::string& t = field.text;
          while (i < t.size()) {
            while (i < t.size() && space(t[i])) ++i;
            const std::size_t j = i;
            while (i < t.size() && !space(t[i])) ++i;
            if (i > j) field.items.push_back(t.substr(j, i - j));
          }
          field.text.clear();
        }
        if (!add_field(node, field_name, std::move(field), error)) return fail(error, error);
      }
      return close_tag(tag, error);
    }
    pos_ = content;
    if (!text(node.text, error)) return false;
    node.scalar = true;
    if (node.text.size() >= 2 && node.text.front() == '"' && node.text.back() == '"') {
      node.quoted = true;
      node.text = node.text.substr(1, node.text.size() - 2);
    }
    return close_tag(tag, error);
  }

  std::string_view s_;
  std::size_t pos_{0};
};

// --- numbers ----------------------------------------------------------------------------------------

bool to_int(const Node& n, int& out) {
  if (!n.scalar || n.quoted || n.text.empty()) return false;
  const char* b = n.text.data();
  const char* e = b + n.text.size();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

/// A number as cv::FileStorage writes it ("550.", "2.5e-01", ".Nan", ".Inf"); false when it is
/// none; non-finite values parse (and are rejected by the caller with their own reason).
bool to_double(const std::string& t, double& out) {
  if (t == ".Nan" || t == ".nan" || t == ".NaN" || t == ".NAN") {
    out = std::nan("");
    return true;
  }
  if (t == ".Inf" || t == ".inf" || t == "+.Inf" || t == "-.Inf" || t == "-.inf" || t == "+.inf") {
    out = t[0] == '-' ? -HUGE_VAL : HUGE_VAL;
    return true;
  }
  if (t.empty()) return false;
  const char* b = t.data();
  const char* e = b + t.size();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

/// The value as OpenCV stores it in a matrix of element type dt: 'd' as written, 'f' rounded to
/// float, the integer types only whole numbers in their range (OpenCV would round and saturate
/// them silently; a calibration with such an entry is malformed, not rounded).
bool as_element_type(char dt, double& v) {
  double lo = 0.0;
  double hi = 0.0;
  switch (dt) {
    case 'd':
      return true;
    case 'f':
      if (std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) return false;
      v = static_cast<double>(static_cast<float>(v));
      return true;
    case 'u': lo = 0.0; hi = 255.0; break;
    case 'c': lo = -128.0; hi = 127.0; break;
    case 'w': lo = 0.0; hi = 65535.0; break;
    case 's': lo = -32768.0; hi = 32767.0; break;
    default: lo = -2147483648.0; hi = 2147483647.0; break;  // 'i'
  }
  return v == std::floor(v) && v >= lo && v <= hi;
}

const Node* field(const Node& m, const char* name) {
  for (std::size_t i = 0; i < m.field_names.size(); ++i) {
    if (m.field_names[i] == name) return &m.field_values[i];
  }
  return nullptr;
}

}  // namespace

bool Document::parse(std::string_view bytes, Document& out, std::string& error) {
  out.root = Node{};
  out.root.map = true;
  if (bytes.size() > kMaxFileBytes) {
    error = "larger than " + std::to_string(kMaxFileBytes / 1024) + " KiB (a calibration file is a few KiB)";
    return false;
  }
  if (bytes.find('\0') != std::string_view::npos) {
    error = "a NUL byte: not a text file";
    return false;
  }
  std::size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\n' || bytes[i] == '\r')) ++i;
  const bool ok = i < bytes.size() && bytes[i] == '<' ? XmlReader(bytes).parse(out.root, error)
                                                     : parse_yaml(bytes, out.root, error);
  if (!ok) {
    out.root.field_names.clear();
    out.root.field_values.clear();
  }
  return ok;
}

bool Document::integer(const char* name, int& out, std::string& error) const {
  const Node* n = field(root, name);
  if (n == nullptr || !to_int(*n, out)) {
    error = std::string(name) + ": missing or not an integer";
    return false;
  }
  return true;
}

bool Document::matrix(const char* name, int rows, int cols, Matrix& out, std::string& error) const {
  const Node* n = field(root, name);
  if (n == nullptr) {
    error = std::string(name) + ": missing";
    return false;
  }
  if (!n->map || n->type_id != "opencv-matrix") {
    error = std::string(name) + ": not an opencv-matrix";
    return false;
  }
  const Node* n_rows = field(*n, "rows");
  const Node* n_cols = field(*n, "cols");
  const Node* dt = field(*n, "dt");
  const Node* data = field(*n, "data");
  Matrix m;
  if (n_rows == nullptr || n_cols == nullptr || dt == nullptr || data == nullptr || !to_int(*n_rows, m.rows) ||
      !to_int(*n_cols, m.cols) || m.rows < 1 || m.rows > kMaxDim || m.cols < 1 || m.cols > kMaxDim || !dt->scalar ||
      dt->text.size() != 1 || std::string_view("ucwsifd").find(dt->text[0]) == std::string_view::npos || !data->list ||
      data->items.size() != static_cast<std::size_t>(m.rows * m.cols)) {
    error = std::string(name) + ": not an opencv-matrix of at most 16x16 numbers (rows, cols, dt, data)";
    return false;
  }
  m.data.resize(data->items.size());
  for (std::size_t i = 0; i < data->items.size(); ++i) {
    if (data->quoted_items || !to_double(data->items[i], m.data[i])) {
      error = std::string(name) + ": data entry " + std::to_string(i + 1) + " is not a number";
      return false;
    }
    if (!std::isfinite(m.data[i])) {
      error = std::string(name) + ": non-finite entry";
      return false;
    }
    if (!as_element_type(dt->text[0], m.data[i])) {
      error = std::string(name) + ": data entry " + std::to_string(i + 1) + " does not fit dt " + dt->text;
      return false;
    }
  }
  if ((rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols)) {
    error = std::string(name) + ": must be a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
    return false;
  }
  out = std::move(m);
  return true;
}

}  // namespace cellguard::config::filestorage
