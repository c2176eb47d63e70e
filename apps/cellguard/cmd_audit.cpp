// `cellguard audit --out DIR [inputs]`: the certification audit report (issue 14, SR-12, SR-16).
// Gathers
//   - the requirements of SPEC §10 (--spec; default ../shared/SPEC.md beside the checkout, as
//     the tests find ../shared/data) — a missing SPEC is an error, never an empty matrix;
//   - the requirement -> test matrix: each CTest test's SR-xx labels (--ctest-json, the output of
//     `ctest --show-only=json-v1`), its last result in each CTest JUnit file (--junit NAME=FILE,
//     `ctest --output-junit`), and each HIL scenario's `requirements:` with its verdict (--hil DIR,
//     the rig's summary.json);
//   - the HIL timing evidence (stage histograms merged over the scenarios' evidence.json);
//   - instruction budgets per stage (--instructions, tests/bench/instruction_budgets.sh) against
//     toolchain/budgets.yaml (--budgets);
//   - the versions of every library linked into cellguard (this process's mappings, resolved to
//     Debian packages) and of the header-only ones, and the cell config's SHA-256 (--config).
// The audit fails (exit 1) when a requirement has no test, a test or scenario tracing it failed
// or never ran, a label names no SPEC requirement, a budget is exceeded or unmeasured, or a
// test failed. Exit 2 when an input is missing or unreadable. `--only budgets` checks the
// budgets alone (the CTest test instruction_budgets). Writes DIR/audit.{html,md,json}.
#include <fmt/core.h>
#include <spdlog/version.h>
#include <yaml-cpp/yaml.h>

#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cellguard/audit.hpp"
#include "cellguard/command.hpp"
#include "cellguard/config/config.hpp"
#include "cellguard/config/yaml_reader.hpp"
#include "cellguard/link/participant.hpp"

#ifndef CELLGUARD_DEFAULT_SPEC
#define CELLGUARD_DEFAULT_SPEC ""
#endif

namespace cellguard::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using audit::Audit;
using audit::Finding;

struct AuditArgs {
  std::string out;
  std::string spec;
  std::string ctest_json;
  std::vector<std::string> junit;
  std::string hil;
  std::string instructions;
  std::string budgets;
  std::string config;
  std::string only;
};

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string slurp(const std::string& path, const char* what) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(std::string(what) + ": cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool is_sr(const std::string& s) { return std::regex_match(s, std::regex("SR-[0-9][0-9]")); }

// ---- SPEC §10 -------------------------------------------------------------------------------

std::string find_spec(const std::string& given, std::vector<std::string>& tried) {
  std::vector<std::string> candidates;
  if (!given.empty()) {
    candidates.push_back(given);
  } else {
    if (const char* env = std::getenv("CELLGUARD_SPEC")) candidates.emplace_back(env);
    if (std::string(CELLGUARD_DEFAULT_SPEC).size() > 0) candidates.emplace_back(CELLGUARD_DEFAULT_SPEC);
    candidates.emplace_back("../shared/SPEC.md");
  }
  for (const auto& c : candidates) {
    tried.push_back(c);
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::absolute(c).lexically_normal().string();
  }
  return "";
}

/// Rows "| SR-01 | text |" of the requirements table.
std::vector<audit::Requirement> parse_spec(const std::string& text) {
  std::vector<audit::Requirement> out;
  std::istringstream in(text);
  std::string line;
  const std::regex row(R"(^\|\s*(SR-[0-9][0-9])\s*\|\s*(.*?)\s*\|\s*$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, row)) out.push_back({m[1], m[2]});
  }
  return out;
}

// ---- CTest: labels and JUnit results -------------------------------------------------------

void read_ctest_json(const std::string& path, Audit& a) {
  json j;
  try {
    j = json::parse(slurp(path, "--ctest-json"));
  } catch (const json::exception& e) {
    throw InputError("--ctest-json: " + path + ": not JSON: " + e.what());
  }
  if (!j.contains("tests")) throw InputError("--ctest-json: " + path + ": no \"tests\" (ctest --show-only=json-v1)");
  for (const auto& t : j["tests"]) {
    audit::TestCase tc;
    tc.name = t.value("name", "");
    for (const auto& p : t.value("properties", json::array())) {
      if (p.value("name", "") != "LABELS") continue;
      for (const auto& l : p["value"]) {
        const std::string s = l.get<std::string>();
        (is_sr(s) ? tc.requirements : tc.labels).push_back(s);
      }
    }
    a.tests.push_back(std::move(tc));
  }
}

/// Attribute value of name="..." inside one XML start tag (CTest escapes &, <, >, ").
std::string attr(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto p = tag.find(key);
  if (p == std::string::npos) return "";
  const auto q = tag.find('"', p + key.size());
  std::string v = tag.substr(p + key.size(), q == std::string::npos ? std::string::npos : q - p - key.size());
  for (const auto& [e, c] : {std::pair<std::string, std::string>{"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""},
                             {"&apos;", "'"}, {"&amp;", "&"}}) {
    for (auto i = v.find(e); i != std::string::npos; i = v.find(e, i + c.size())) v.replace(i, e.size(), c);
  }
  return v;
}

void read_junit(const std::string& spec, Audit& a) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--junit wants NAME=FILE, got '" + spec + "'");
  const std::string build = spec.substr(0, eq);
  const std::string path = spec.substr(eq + 1);
  const std::string xml = slurp(path, "--junit");
  if (xml.find("<testsuite") == std::string::npos) throw InputError("--junit: " + path + ": not a JUnit file");
  // One build's results may come in several files (toolchain/test.sh runs the "cpu" tests in a
  // pass of their own): the build is listed once, its tests' runs from every file.
  if (std::find(a.builds.begin(), a.builds.end(), build) == a.builds.end()) a.builds.push_back(build);
  std::size_t pos = 0;
  std::size_t n = 0;
  while ((pos = xml.find("<testcase ", pos)) != std::string::npos) {
    const auto end = xml.find('>', pos);
    if (end == std::string::npos) throw InputError("--junit: " + path + ": truncated");
    const std::string tag = xml.substr(pos, end - pos + 1);
    const bool self_closing = tag.size() >= 2 && tag[tag.size() - 2] == '/';
    std::string body;
    if (!self_closing) {
      const auto close = xml.find("</testcase>", end);
      body = xml.substr(end + 1, close == std::string::npos ? std::string::npos : close - end - 1);
    }
    audit::TestRun run;
    run.build = build;
    const std::string status = attr(tag, "status");
    run.time_s = std::atof(attr(tag, "time").c_str());
    if (status == "fail" || body.find("<failure") != std::string::npos || body.find("<error") != std::string::npos) {
      run.status = "fail";
    } else if (body.find("<skipped") != std::string::npos || status == "disabled" || status == "skipped") {
      run.status = "skipped";
    } else if (status == "run" || status.empty()) {
      run.status = "pass";
    } else {
      run.status = "notrun";
    }
    const std::string name = attr(tag, "name");
    auto it = std::find_if(a.tests.begin(), a.tests.end(), [&](const audit::TestCase& t) { return t.name == name; });
    if (it == a.tests.end()) {
      a.tests.push_back({name, {}, {}, {}});
      it = std::prev(a.tests.end());
    }
    it->runs.push_back(run);
    pos = end;
    ++n;
  }
  if (n == 0) throw InputError("--junit: " + path + ": no test case (ctest ran no test?)");
}

// ---- HIL -------------------------------------------------------------------------------------

/// j[key] when it is a number, else fallback (evidence fields are null for empty stages).
template <class T>
T num_or(const json& j, const char* key, T fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<T>() : fallback;
}

/// Stage histograms of every scenario's evidence.json, summed bucket by bucket.
json merge_evidence(const fs::path& dir, const json& summary) {
  json merged = json::object();
  std::size_t runs = 0;
  for (const auto& r : summary.value("results", json::array())) {
    const fs::path ev = dir / r.value("scenario", "") / "evidence.json";
    std::ifstream f(ev);
    if (!f) continue;
    json e;
    try {
      e = json::parse(f);
    } catch (const json::exception&) {
      continue;
    }
    if (!e.contains("timing") || !e["timing"].contains("stages")) continue;
    ++runs;
    for (const auto& [stage, h] : e["timing"]["stages"].items()) {
      json& m = merged[stage];
      if (m.is_null()) m = {{"buckets", json::object()}, {"count", 0}, {"max_ns", 0}, {"min_ns", INT64_MAX}};
      for (const auto& b : h.value("buckets", json::array())) {
        if (!b.is_array() || b.size() != 3 || !b[0].is_number() || !b[2].is_number()) continue;
        // The overflow bucket has no upper edge (null): up to the stage's maximum.
        const std::int64_t lo = b[0].get<std::int64_t>();
        const std::int64_t hi = b[1].is_number() ? b[1].get<std::int64_t>()
                                                 : std::max(2 * lo, num_or<std::int64_t>(h, "max_ns", 2 * lo));
        const std::string key = std::to_string(lo) + ":" + std::to_string(hi);
        m["buckets"][key] = m["buckets"].value(key, std::uint64_t{0}) + b[2].get<std::uint64_t>();
      }
      const auto count = num_or<std::uint64_t>(h, "count", 0);
      m["count"] = m["count"].get<std::uint64_t>() + count;
      if (count == 0) continue;
      m["max_ns"] = std::max(m["max_ns"].get<std::int64_t>(), num_or<std::int64_t>(h, "max_ns", 0));
      m["min_ns"] = std::min(m["min_ns"].get<std::int64_t>(), num_or<std::int64_t>(h, "min_ns", INT64_MAX));
    }
    merged["_deadline_misses"] = num_or<std::uint64_t>(merged, "_deadline_misses", 0) +
                                 num_or<std::uint64_t>(e["timing"], "deadline_misses", 0);
    merged["_ticks"] = num_or<std::uint64_t>(merged, "_ticks", 0) + num_or<std::uint64_t>(e["timing"], "ticks", 0);
    merged["_overrun_faults"] = num_or<std::uint64_t>(merged, "_overrun_faults", 0) +
                                num_or<std::uint64_t>(e["timing"], "overrun_faults", 0);
    merged["_real_time"] = (!merged.contains("_real_time") || merged["_real_time"].get<bool>()) &&
                           e.contains("real_time") && e["real_time"].is_boolean() && e["real_time"].get<bool>();
  }
  merged["_runs"] = runs;
  return merged;
}

void read_hil(const std::string& dir, Audit& a) {
  const fs::path sp = fs::path(dir) / "summary.json";
  json s;
  try {
    s = json::parse(slurp(sp.string(), "--hil"));
  } catch (const json::exception& e) {
    throw InputError("--hil: " + sp.string() + ": not JSON: " + e.what());
  }
  a.hil_dir = fs::absolute(dir).lexically_normal().string();
  a.hil_summary = s;
  for (const auto& r : s.value("results", json::array())) {
    audit::ScenarioRun sc;
    sc.name = r.value("scenario", "");
    sc.file = r.value("file", "");
    sc.verdict = r.value("verdict", "fail");
    for (const auto& q : r.value("requirements", json::array())) sc.requirements.push_back(q.get<std::string>());
    sc.row = r;
    a.scenarios.push_back(std::move(sc));
  }
  a.evidence = merge_evidence(dir, s);
}

// ---- budgets ---------------------------------------------------------------------------------

// toolchain/budgets.yaml through config's strict YAML reader: every key known, each error as
// file:line:column: key: reason.
std::vector<audit::Budget> parse_budgets(const std::string& budgets) {
  YAML::Node y;
  try {
    y = YAML::LoadFile(budgets);
  } catch (const YAML::ParserException& e) {
    throw InputError("--budgets: " + budgets + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError("--budgets: " + budgets + ": " + e.what());
  }
  namespace yaml = config::yaml;
  yaml::Context ctx;
  ctx.file = budgets;
  std::vector<audit::Budget> out;
  {
    yaml::Section root(ctx, y, "", {1, 1});
    if (!root.present("stages") || !root.child("stages").IsMap()) {
      root.error("stages", "must be a mapping: stage: {budget, measured, headroom}");
    } else {
      for (const auto& kv : root.child("stages")) {
        audit::Budget b;
        b.stage = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
        yaml::Section n(ctx, kv.second, "stages." + b.stage, yaml::position(kv.second));
        if (!n.present("budget")) n.error("budget", "missing: instructions allowed per unit of work");
        n.integer("budget", b.budget, 0, std::numeric_limits<std::int64_t>::max());
        std::int64_t measured = 0;  // documentation: the count when the budget was set
        n.integer("measured", measured, 0, std::numeric_limits<std::int64_t>::max());
        n.text("headroom", b.why);
        out.push_back(b);
      }
    }
  }
  if (!ctx.errors.empty()) {
    std::string msg = "--budgets:";
    for (const auto& e : ctx.errors) msg += "\n  " + e.format();
    throw InputError(msg);
  }
  return out;
}

void read_budgets(const std::string& budgets, const std::string& instructions, Audit& a) {
  std::vector<audit::Budget> parsed = parse_budgets(budgets);
  a.budgets_path = fs::absolute(budgets).lexically_normal().string();
  json m = json::object();
  if (!instructions.empty()) {
    try {
      m = json::parse(slurp(instructions, "--instructions")).value("stages", json::object());
    } catch (const json::exception& e) {
      throw InputError("--instructions: " + instructions + ": not JSON: " + e.what());
    }
  }
  for (audit::Budget& b : parsed) {
    if (m.contains(b.stage)) {
      b.measured = num_or<std::int64_t>(m[b.stage], "instructions", -1);
      b.unit = m[b.stage].value("unit", "");
    }
    a.budgets.push_back(b);
  }
  for (const auto& item : m.items()) {
    const std::string& stage = item.key();
    const json& v = item.value();
    if (std::none_of(a.budgets.begin(), a.budgets.end(), [&](const audit::Budget& b) { return b.stage == stage; })) {
      audit::Budget b;
      b.stage = stage;
      b.measured = num_or<std::int64_t>(v, "instructions", -1);
      b.unit = v.value("unit", "");
      a.budgets.push_back(b);
    }
  }
}

// ---- libraries -------------------------------------------------------------------------------

std::string run_capture(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void read_libraries(Audit& a) {
  // Compile time: what was built in (header-only or static) and the headers built against.
  const auto v3 = [](int x, int y, int z) { return std::to_string(x) + "." + std::to_string(y) + "." + std::to_string(z); };
  a.libraries.push_back({"Eigen", "compile time (header-only)", v3(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)});
  a.libraries.push_back({"nlohmann-json", "compile time (header-only)",
                         v3(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)});
  a.libraries.push_back({"CLI11", "compile time (header-only)", CLI11_VERSION});
  a.libraries.push_back({"OpenCV headers", "compile time", CV_VERSION});
  a.libraries.push_back({"Cyclone DDS headers", "compile time", link::cyclone_version()});
  a.libraries.push_back({"spdlog headers", "compile time", v3(SPDLOG_VER_MAJOR, SPDLOG_VER_MINOR, SPDLOG_VER_PATCH)});
  a.libraries.push_back({"fmt headers", "compile time", std::to_string(FMT_VERSION)});
  a.libraries.push_back({"compiler", "compile time", __VERSION__});
  // Run time: every shared object mapped into this process (the controller binary itself).
  std::set<std::string> paths;
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string p = line.substr(slash);
    if (p.find(".so") != std::string::npos) paths.insert(p);
  }
  std::string q;
  for (const auto& p : paths) q += " " + shell_quote(p);
  std::map<std::string, std::string> owner;  // path -> package
  if (!paths.empty()) {
    // dpkg knows the merged-/usr libraries under /lib too: ask for both spellings.
    std::string alt;
    for (const auto& p : paths) {
      if (p.rfind("/usr/lib/", 0) == 0) alt += " " + shell_quote(p.substr(4));
    }
    std::istringstream in(run_capture("dpkg-query -S" + q + alt + " 2>/dev/null"));
    while (std::getline(in, line)) {
      const auto c = line.find(": ");
      if (c == std::string::npos) continue;
      std::string pkg = line.substr(0, c);
      std::string path = line.substr(c + 2);
      if (pkg.find(',') != std::string::npos) pkg = pkg.substr(0, pkg.find(','));
      owner[path] = pkg;
      owner["/usr" + path] = pkg;
    }
  }
  std::set<std::string> pkgs;
  for (const auto& [p, pkg] : owner) pkgs.insert(pkg);
  std::map<std::string, std::string> version;
  if (!pkgs.empty()) {
    std::string pq;
    for (const auto& p : pkgs) pq += " " + shell_quote(p);
    std::istringstream in(run_capture("dpkg-query -W -f='${binary:Package} ${Version}\\n'" + pq + " 2>/dev/null"));
    while (std::getline(in, line)) {
      const auto sp = line.find(' ');
      if (sp == std::string::npos) continue;
      std::string name = line.substr(0, sp);
      version[name] = line.substr(sp + 1);
      if (name.find(':') != std::string::npos) version[name.substr(0, name.find(':'))] = line.substr(sp + 1);
    }
  }
  for (const auto& p : paths) {
    const std::string lib = fs::path(p).filename().string();
    const auto o = owner.find(p);
    const std::string pkg = o == owner.end() ? "(not from a Debian package)" : o->second;
    std::string ver = "?";
    if (o != owner.end()) {
      std::string base = pkg.substr(0, pkg.find(':'));
      if (auto v = version.find(pkg); v != version.end()) ver = v->second;
      else if (auto w = version.find(base); w != version.end()) ver = w->second;
    }
    a.libraries.push_back({lib, pkg, ver});
  }
}

// ---- verdict ---------------------------------------------------------------------------------

void judge(Audit& a) {
  std::set<std::string> known;
  for (const auto& r : a.requirements) known.insert(r.id);
  for (const auto& t : a.tests) {
    for (const auto& q : t.requirements) {
      if (!known.count(q)) a.failures.push_back({"unknown_requirement", t.name, q + " is not a requirement of SPEC §10"});
    }
    if (t.requirements.empty()) a.warnings.push_back({"no_requirement", t.name, "this test traces no requirement"});
    for (const auto& r : t.runs) {
      if (r.status == "fail") a.failures.push_back({"failing", t.name, "failed in " + r.build});
    }
    if (t.runs.empty() && !a.builds.empty()) {
      a.warnings.push_back({"not_run", t.name, "registered, but in no JUnit file given"});
    }
  }
  for (const auto& s : a.scenarios) {
    for (const auto& q : s.requirements) {
      if (!known.count(q)) a.failures.push_back({"unknown_requirement", s.name, q + " is not a requirement of SPEC §10"});
    }
    if (s.requirements.empty()) a.warnings.push_back({"no_requirement", s.name, "this scenario traces no requirement"});
    if (s.verdict != "pass") a.failures.push_back({"hil", s.name, "HIL verdict " + s.verdict});
  }
  for (const auto& r : a.requirements) {
    const audit::Trace tr = audit::trace(a, r.id);
    if (tr.tests.empty() && tr.scenarios.empty()) {
      a.failures.push_back({"untraced", r.id, "no test or scenario declares " + r.id});
      continue;
    }
    std::size_t ran = 0;
    for (const auto* t : tr.tests) {
      if (audit::overall(*t) == "pass" || audit::overall(*t) == "fail") ++ran;
    }
    ran += tr.scenarios.size();
    if (ran == 0 && !(a.builds.empty() && a.scenarios.empty())) {
      a.failures.push_back({"not_run", r.id, "no test tracing " + r.id + " has a result"});
    }
  }
  for (const auto& b : a.budgets) {
    if (b.budget < 0) {
      a.failures.push_back({"budget", b.stage, "measured but no budget in " + a.budgets_path});
    } else if (b.measured < 0) {
      a.failures.push_back({"budget", b.stage, "has a budget but was not measured"});
    } else if (b.measured > b.budget) {
      a.failures.push_back({"budget", b.stage,
                            std::to_string(b.measured) + " instructions exceed the budget of " + std::to_string(b.budget)});
    }
  }
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

int run_audit(const AuditArgs& args) {
  Audit a;
  a.generated_utc = utc_now();
  try {
    if (args.only == "budgets") {
      if (args.budgets.empty() || args.instructions.empty()) {
        throw InputError("--only budgets needs --budgets and --instructions");
      }
      read_budgets(args.budgets, args.instructions, a);
      judge(a);
      std::printf("%-14s %14s %14s %7s  %s\n", "stage", "measured", "budget", "use", "verdict");
      for (const auto& b : a.budgets) {
        std::printf("%-14s %14lld %14lld %6.1f%%  %s\n", b.stage.c_str(), static_cast<long long>(b.measured),
                    static_cast<long long>(b.budget),
                    b.budget > 0 ? 100.0 * static_cast<double>(b.measured) / static_cast<double>(b.budget) : 0.0,
                    b.ok() ? "within" : "EXCEEDED / missing");
      }
      for (const auto& f : a.failures) std::fprintf(stderr, "cellguard audit: budget %s: %s\n", f.subject.c_str(), f.detail.c_str());
      return a.passed() ? kExitOk : kExitFailure;
    }
    if (args.only != "") throw InputError("--only: only 'budgets' is known");
    if (args.out.empty()) throw InputError("--out DIR is required");
    std::vector<std::string> tried;
    a.spec_path = find_spec(args.spec, tried);
    if (a.spec_path.empty()) {
      std::string t;
      for (const auto& x : tried) t += (t.empty() ? "" : ", ") + x;
      throw InputError("SPEC.md not found (looked in: " + t +
                       "); it lives in ../shared/ beside the checkout, or pass --spec FILE");
    }
    a.requirements = parse_spec(slurp(a.spec_path, "--spec"));
    if (a.requirements.empty()) throw InputError(a.spec_path + ": no requirement rows (| SR-xx | ... |) found");
    if (!args.ctest_json.empty()) read_ctest_json(args.ctest_json, a);
    for (const auto& j : args.junit) read_junit(j, a);
    if (!args.hil.empty()) read_hil(args.hil, a);
    if (!args.budgets.empty()) read_budgets(args.budgets, args.instructions, a);
    const std::string cfg_text = args.config.empty() ? config::default_yaml() : slurp(args.config, "--config");
    a.config_path = args.config.empty() ? "<embedded default cell>" : fs::absolute(args.config).lexically_normal().string();
    a.config_sha256 = audit::sha256_hex(cfg_text);
    const config::LoadResult loaded = args.config.empty() ? config::load_default() : config::load_file(args.config);
    if (!loaded.ok()) throw InputError("--config: " + loaded.errors.front().format());
    a.config_name = loaded.config->name;
    read_libraries(a);
  } catch (const InputError& e) {
    std::fprintf(stderr, "cellguard audit: %s\n", e.what());
    return kExitInvalid;
  }
  if (args.ctest_json.empty()) a.warnings.push_back({"input", "--ctest-json", "no CTest test list: the matrix has only HIL scenarios"});
  if (args.junit.empty()) a.warnings.push_back({"input", "--junit", "no JUnit results: tests show no result"});
  if (args.hil.empty()) a.warnings.push_back({"input", "--hil", "no HIL run: no verdicts or timing evidence"});
  if (args.budgets.empty()) a.warnings.push_back({"input", "--budgets", "no instruction budgets checked"});
  judge(a);
  if (const std::string err = audit::write_report(a, args.out); !err.empty()) {
    std::fprintf(stderr, "cellguard audit: %s\n", err.c_str());
    return kExitFailure;
  }
  std::size_t traced = 0;
  for (const auto& r : a.requirements) {
    const audit::Trace t = audit::trace(a, r.id);
    if (!t.tests.empty() || !t.scenarios.empty()) ++traced;
  }
  std::printf("cellguard audit: %s — %zu of %zu requirements traced, %zu tests, %zu scenarios, %zu budgets; report %s/audit.html\n",
              a.passed() ? "PASS" : "FAIL", traced, a.requirements.size(), a.tests.size(), a.scenarios.size(),
              a.budgets.size(), args.out.c_str());
  for (const auto& f : a.failures) std::printf("  FAIL %-20s %-24s %s\n", f.kind.c_str(), f.subject.c_str(), f.detail.c_str());
  return a.passed() ? kExitOk : kExitFailure;
}

std::function<int()> setup(CLI::App& sub) {
  auto args = std::make_shared<AuditArgs>();
  sub.add_option("--out", args->out, "output folder: audit.html (self-contained), audit.md, audit.json, plots/");
  sub.add_option("--spec", args->spec, "SPEC.md (default: ../shared/SPEC.md beside the checkout)");
  sub.add_option("--ctest-json", args->ctest_json, "`ctest --show-only=json-v1` output: the tests and their SR labels");
  sub.add_option("--junit", args->junit, "NAME=FILE of `ctest --output-junit` (repeatable: one per build)");
  sub.add_option("--hil", args->hil, "HIL output folder (summary.json, per-scenario evidence.json)");
  sub.add_option("--instructions", args->instructions, "tests/bench/instruction_budgets.sh output");
  sub.add_option("--budgets", args->budgets, "toolchain/budgets.yaml");
  sub.add_option("--config", args->config, "cell configuration to fingerprint (default: the embedded cell)");
  sub.add_option("--only", args->only, "'budgets': check the instruction budgets only (exit 1 when exceeded)");
  return [args] { return run_audit(*args); };
}

}  // namespace

namespace audit {

Trace trace(const Audit& a, const std::string& requirement) {
  Trace t;
  for (const auto& x : a.tests) {
    if (std::find(x.requirements.begin(), x.requirements.end(), requirement) != x.requirements.end()) t.tests.push_back(&x);
  }
  for (const auto& s : a.scenarios) {
    if (std::find(s.requirements.begin(), s.requirements.end(), requirement) != s.requirements.end()) {
      t.scenarios.push_back(&s);
    }
  }
  return t;
}

std::string overall(const TestCase& t) {
  if (t.runs.empty()) return "notrun";
  bool any_pass = false;
  for (const auto& r : t.runs) {
    if (r.status == "fail") return "fail";
    any_pass = any_pass || r.status == "pass";
  }
  return any_pass ? "pass" : t.runs.front().status;
}

}  // namespace audit

static const Registrar kReg{{"audit", "certification audit report: requirement -> test matrix, HIL, budgets, versions",
                             &setup}};

}  // namespace cellguard::app
