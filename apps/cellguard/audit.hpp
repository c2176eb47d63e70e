#pragma once
// `cellguard audit` (issue 14, SR-12, SR-16): one report for an assessor. The data it gathers
// (cmd_audit.cpp) and the two renderings of it (audit_report.cpp): a self-contained HTML page
// with inline SVG plots, and the same as Markdown with the plots as SVG files beside it.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cellguard::app::audit {

struct Requirement {
  std::string id;    ///< "SR-01"
  std::string text;  ///< the requirement's sentence from SPEC §10
};

struct TestRun {
  std::string build;   ///< the JUnit file's name (e.g. "release", "asan")
  std::string status;  ///< pass | fail | skipped | notrun
  double time_s{0.0};
};

/// A CTest test, with its SR labels and its result in each JUnit file given.
struct TestCase {
  std::string name;
  std::vector<std::string> requirements;
  std::vector<std::string> labels;  ///< the other labels
  std::vector<TestRun> runs;
};

/// A HIL scenario of the run summary (hil/README.md), with its `requirements:`.
struct ScenarioRun {
  std::string name;
  std::string file;
  std::string verdict;  ///< pass | fail
  std::vector<std::string> requirements;
  nlohmann::json row;   ///< the summary's result entry
};

struct Budget {
  std::string stage;
  std::string unit;          ///< what one unit is (from the measurement)
  std::int64_t measured{-1}; ///< instructions per unit; -1 = not measured
  std::int64_t budget{-1};   ///< from toolchain/budgets.yaml; -1 = no budget
  std::string why;           ///< how the headroom was chosen (budgets.yaml)
  [[nodiscard]] bool ok() const noexcept { return measured >= 0 && budget >= 0 && measured <= budget; }
};

struct Library {
  std::string name;     ///< soname / library
  std::string package;  ///< Debian package (or "compile time")
  std::string version;
};

struct Finding {
  std::string kind;     ///< untraced | failing | not_run | unknown_requirement | budget | hil | input
  std::string subject;  ///< SR id, test, stage or file
  std::string detail;
};

struct Audit {
  std::string generated_utc;
  std::string spec_path;
  std::vector<Requirement> requirements;
  std::vector<std::string> builds;  ///< JUnit names, in the order first given (each once)
  std::vector<TestCase> tests;
  std::string hil_dir;
  std::vector<ScenarioRun> scenarios;
  nlohmann::json hil_summary;       ///< summary.json (targets, table) or null
  nlohmann::json evidence;          ///< merged stage histograms of the HIL runs or null
  std::vector<Budget> budgets;
  std::string budgets_path;
  std::vector<Library> libraries;
  std::string config_path;
  std::string config_sha256;
  std::string config_name;
  std::vector<Finding> failures;    ///< any one fails the audit
  std::vector<Finding> warnings;    ///< reported, not failing
  [[nodiscard]] bool passed() const noexcept { return failures.empty(); }
};

/// Tests and scenarios tracing a requirement.
struct Trace {
  std::vector<const TestCase*> tests;
  std::vector<const ScenarioRun*> scenarios;
};
[[nodiscard]] Trace trace(const Audit& a, const std::string& requirement);

/// "pass" when every run of the test passed, "fail" when one failed, else "notrun"/"skipped".
[[nodiscard]] std::string overall(const TestCase& t);

/// Writes DIR/audit.html (self-contained), DIR/audit.md, DIR/plots/*.svg, DIR/audit.json.
/// Returns "" or the error.
[[nodiscard]] std::string write_report(const Audit& a, const std::string& dir);

/// The audit as JSON (what audit.json holds; CI reads `verdict` and `failures`).
[[nodiscard]] nlohmann::json to_json(const Audit& a);

/// SHA-256 of a byte string, lower-case hex.
[[nodiscard]] std::string sha256_hex(const std::string& bytes);

}  // namespace cellguard::app::audit
