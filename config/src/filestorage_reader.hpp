#pragma once
// The calibration files' reader: OpenCV FileStorage documents (YAML, JSON or XML, as
// cv::FileStorage writes them) read by cellguard's own strict code, not by OpenCV's parser.
// OpenCV 4.6's FileStorage parsers crash on a NUL byte in XML and loop forever on a malformed
// YAML flow sequence (found by fuzzing, SR-14; tests/fuzz/regressions/calibration/); a cell's
// calibration is operator input and must be rejected with a reason, never crash or hang the
// controller. YAML and JSON go through yaml-cpp (the cell file's parser, fuzzed with it), XML
// through a small reader of exactly the shape OpenCV writes (a root element holding one element
// per entry; a matrix element holding rows, cols, dt, data). Only top-level scalars and
// opencv-matrix entries are read; anything else is kept as "not a scalar" and never looked
// into. Not real-time (start-up).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace cellguard::config::filestorage {

/// A 2-D matrix of finite numbers, row-major.
struct Matrix {
  int rows{0};
  int cols{0};
  std::vector<double> data;
  [[nodiscard]] double at(int r, int c) const { return data[static_cast<std::size_t>(r * cols + c)]; }
};

/// The largest file read (a calibration is a few hundred bytes to a few kilobytes).
inline constexpr std::size_t kMaxFileBytes = 1U << 20U;
/// The largest matrix dimension accepted (calibration matrices are at most 4x4, 1x14).
inline constexpr int kMaxDim = 16;

class Document {
 public:
  /// Parses a whole file. The format is chosen as OpenCV's reader chooses it: '<' first (after
  /// white space) is XML, anything else YAML (JSON is read as the YAML flow subset it is).
  /// False with a reason (with its line where the parser knows it).
  static bool parse(std::string_view bytes, Document& out, std::string& error);

  /// The top-level matrix `name` (rows/cols 0: any size); errors name the entry.
  bool matrix(const char* name, int rows, int cols, Matrix& out, std::string& error) const;
  /// The top-level integer `name`.
  bool integer(const char* name, int& out, std::string& error) const;

  /// One parsed entry: a scalar's text, or a matrix's fields (a map of scalars; data as a list).
  struct Node {
    bool scalar{false};
    bool map{false};
    bool quoted{false};             // a quoted scalar (a string, never a number)
    std::string text;               // scalar text
    std::string type_id;            // "opencv-matrix" from a YAML tag, a JSON key or an XML attribute
    std::vector<std::string> field_names;  // map entries, in order (names and values)
    std::vector<Node> field_values;
    std::vector<std::string> items;                     // list items (data), scalar texts
    bool list{false};
    bool quoted_items{false};       // a list item was quoted (a string: the list holds no numbers)
  };
  /// The file's top level: a map of named entries (field_names / field_values), the same shape as
  /// a matrix's fields.
  Node root;
};

}  // namespace cellguard::config::filestorage
