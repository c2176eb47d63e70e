// SR-09: invalid configuration -> rejected with file, line, key and reason; nothing starts.
// Each case writes a small YAML (on top of a valid minimal cell) and checks the first error's
// key and position. Positions are 1-based line:column of the offending value (or key).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cellguard/config/config.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("cellguard-config-" + std::to_string(getpid()));
  fs::create_directories(d / "calibration");
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// A valid cell without sensors (their sections are tested separately below).
const char* kBase =
    "cell: {name: t}\n"                                           // 1
    "camera: {enabled: false}\n"                                  // 2
    "kinect: {enabled: false}\n"                                  // 3
    "watchdog: {camera: {required: false}, kinect: {required: false}}\n";  // 4

LoadResult load_text(const std::string& extra, const std::string& name = "cell.yaml") {
  const fs::path d = temp_dir();
  write(d / name, std::string(kBase) + extra);
  return load_file((d / name).string());
}

void expect_error(const LoadResult& r, const std::string& key, int line, int column = 0) {
  ASSERT_FALSE(r.ok()) << "accepted an invalid config (expected " << key << ")";
  ASSERT_FALSE(r.errors.empty());
  bool found = false;
  for (const auto& e : r.errors) {
    if (e.key == key) {
      found = true;
      EXPECT_EQ(e.line, line) << e.format();
      if (column > 0) {
        EXPECT_EQ(e.column, column) << e.format();
      }
      EXPECT_FALSE(e.reason.empty());
      // (built piecewise: GCC 12 at -O3 warns falsely on `":" + std::to_string(...)`)
      std::string needle(":");
      needle += std::to_string(e.line);
      needle += ':';
      EXPECT_NE(e.format().find(needle), std::string::npos);
    }
  }
  std::string all;
  for (const auto& e : r.errors) all += e.format() + "\n";
  EXPECT_TRUE(found) << "no error for " << key << "; got:\n" << all;
}

TEST(Config, EmbeddedDefaultLoadsAndRunsTheSyntheticCell) {
  const LoadResult r = load_default();
  std::string all;
  for (const auto& e : r.errors) all += e.format() + "\n";
  ASSERT_TRUE(r.ok()) << all;
  const CellConfig& c = *r.config;
  EXPECT_EQ(c.name, "demo-cell");
  EXPECT_EQ(c.camera.source, "synthetic");
  EXPECT_EQ(c.kinect.source.kind, kinect::SourceKind::kSynthetic);
  EXPECT_EQ(c.supervisor.period_ns, 1'000'000);
  EXPECT_EQ(c.loop.period_ns, 1'000'000);
  EXPECT_EQ(c.link.override_deadline_ns, 20'000'000);
  // Calibration read from the embedded FileStorage file.
  EXPECT_EQ(c.camera_calibration.intrinsics.fx, 1100.0);
  EXPECT_EQ(c.camera_calibration.intrinsics.width, 1280);
  EXPECT_EQ(c.camera_calibration.camera_from_world(2, 3), 1.8);
  EXPECT_EQ(c.kinect.extrinsics.world_from_kinect[3], -2.0);
}

TEST(Config, TheShippedCellYamlFileLoads) {
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const LoadResult r = load_file(std::string(src) + "/config/cell.yaml");
  std::string all;
  for (const auto& e : r.errors) all += e.format() + "\n";
  EXPECT_TRUE(r.ok()) << all;
}

TEST(Config, MinimalFileTakesDefaults) {
  const LoadResult r = load_text("");
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.config->supervisor.danger.rho_m, core::DangerParams{}.rho_m);
}

TEST(Config, SR09_UnknownKeyIsAnError) {
  expect_error(load_text("danger:\n  rho_m: 0.8\n  rhoo_m: 0.9\n"), "danger.rhoo_m", 7, 3);
  expect_error(load_text("dangerr: {rho_m: 0.8}\n"), "dangerr", 5, 1);
  expect_error(load_text("link: {domain: 3}\n"), "link.domain", 5, 8);
}

TEST(Config, SR09_EmptyKeyIsNamedAndRejected) {
  // Found by fuzzing (tests/fuzz/regressions/cell_yaml/): an empty key was reported with an
  // empty name. Now it is "keys must be plain names" at its position, at the top level or inside.
  expect_error(load_text("\"\": 1\n"), "?", 5, 1);
  expect_error(load_text("danger: {\"\": 0.8}\n"), "danger.?", 5, 10);
  for (const auto& e : load_text("danger: {? !!null : 1}\n").errors) EXPECT_FALSE(e.key.empty()) << e.format();
}

TEST(Config, SR09_KeyWithAControlCharacterIsNamedAndRejected) {
  // Found by fuzzing (tests/fuzz/regressions/cell_yaml/nul_in_quoted_key.yaml): a quoted key that
  // starts with NUL bytes was reported as "unknown key" under an empty name (the name printed up
  // to its first NUL). Such a key is no plain name: rejected as one, named "?".
  expect_error(load_text(std::string("'\0\0se': 1\n", 10)), "?", 5, 1);
  expect_error(load_text(std::string("danger: {\"rho\tm\": 0.8}\n")), "danger.?", 5, 10);
  const LoadResult r = load_text(std::string("celt: {nablQed: false}\n'\0\0\0\0\0\0\0se}}\n", 36));
  ASSERT_FALSE(r.ok());
  for (const auto& e : r.errors) {
    EXPECT_FALSE(e.key.empty()) << e.format();
    EXPECT_EQ(e.key.find('\0'), std::string::npos) << e.format();
  }
}

TEST(Config, SR09_DuplicateKeyIsAnError) {
  expect_error(load_text("danger:\n  rho_m: 0.8\n  rho_m: 0.2\n"), "danger.rho_m", 7, 3);
}

TEST(Config, SR09_WrongTypes) {
  expect_error(load_text("danger: {rho_m: far}\n"), "danger.rho_m", 5, 17);
  expect_error(load_text("danger: {rho_m: [1, 2]}\n"), "danger.rho_m", 5);
  expect_error(load_text("danger: {rho_m: \"0.8\"}\n"), "danger.rho_m", 5);  // a string, not a number
  expect_error(load_text("loop: {priority: 80.5}\n"), "loop.priority", 5);
  expect_error(load_text("link: {publish_obstacles: yes}\n"), "link.publish_obstacles", 5);
  expect_error(load_text("danger: 3\n"), "danger", 5);
  expect_error(load_text("robot_interface: {sim: {start_m: [1, 2]}}\n"), "robot_interface.sim.start_m", 5);
  expect_error(load_text("tracker: {noise_model: kalman}\n"), "tracker.noise_model", 5);
}

TEST(Config, SR09_NonFiniteValues) {
  expect_error(load_text("danger: {rho_m: .nan}\n"), "danger.rho_m", 5);
  expect_error(load_text("ssm: {t_r_s: .inf}\n"), "ssm.t_r_s", 5);
}

TEST(Config, SR09_OutOfRangeReportedAtTheKeyCoreNames) {
  // core::validate names the field; the loader finds its YAML position.
  expect_error(load_text("danger:\n  f_head_mps: 0.1\n  rho_m: 50.0\n"), "danger.rho_m", 7, 10);
  {
    const fs::path d = temp_dir();
    write(d / "w.yaml",
          "cell: {name: t}\ncamera: {enabled: false}\nkinect: {enabled: false}\n"
          "watchdog:\n  camera: {required: false}\n  kinect: {required: false}\n  robot: {max_age_ms: 0.5}\n");
    expect_error(load_file((d / "w.yaml").string()), "watchdog.robot.max_age_ms", 7, 23);
  }
  expect_error(load_text("loop: {period_ms: 500}\n"), "loop.period_ms", 5);
  expect_error(load_text("link: {domain_id: 300}\n"), "link.domain_id", 5);
  expect_error(load_text("limits: {max_tcp_speed_mps: -1}\n"), "limits.max_tcp_speed_mps", 5);
}

TEST(Config, SR09_InconsistentCombinations) {
  // core: escape distance must be below rho.
  expect_error(load_text("danger: {rho_m: 0.3}\nstrategy: {escape_distance_m: 0.4}\n"), "strategy.escape_distance_m", 6);
  // link deadline beyond the SSM reaction time that must cover it.
  expect_error(load_text("link: {override_deadline_ms: 80, override_lease_ms: 100}\n"), "link.override_deadline_ms", 5);
  // both a local camera and a DDS camera stream.
  {
    const fs::path d = temp_dir();
    write(d / "two.yaml",
          "cell: {name: t}\ncamera: {source: synthetic}\nkinect: {enabled: false}\n"
          "watchdog: {kinect: {required: false}}\nlink:\n  subscribe_obstacles: true\n");
    expect_error(load_file((d / "two.yaml").string()), "link.subscribe_obstacles", 6, 24);
  }
  // the robot's limit below the controller's.
  expect_error(load_text("robot_interface: {max_tcp_speed_mps: 0.5, sim: {nominal_speed_mps: 0.2}}\n"),
               "robot_interface.max_tcp_speed_mps", 5);
  // the simulated robot brakes less than the SSM assumes.
  expect_error(load_text("robot_interface: {sim: {stop_decel_mps2: 1.0}}\n"), "robot_interface.sim.stop_decel_mps2", 5);
}

TEST(Config, SR09_RequiredStreamWithoutSource) {
  const fs::path d = temp_dir();
  write(d / "c.yaml",
        "cell: {name: t}\ncamera: {enabled: false}\nkinect: {enabled: false}\n"
        "watchdog:\n  camera: {required: true}\n  kinect: {required: false}\n");
  const LoadResult r = load_file((d / "c.yaml").string());
  expect_error(r, "watchdog.camera.required", 5);
}

TEST(Config, SR09_YamlSyntaxErrorHasItsLine) {
  const LoadResult r = load_text("danger: {rho_m: 0.8\nssm: {}\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors[0].key, "(document)");
  EXPECT_GE(r.errors[0].line, 5);
}

TEST(Config, SR09_CalibrationFileProblems) {
  const fs::path d = temp_dir();
  auto with_cal = [&](const std::string& cal_text) {
    write(d / "calibration" / "cam.yaml", cal_text);
    write(d / "c.yaml",
          "cell: {name: t}\n"
          "camera:\n"
          "  source: synthetic\n"
          "  calibration_file: calibration/cam.yaml\n"
          "kinect: {enabled: false}\n"
          "watchdog: {kinect: {required: false}}\n");
    return load_file((d / "c.yaml").string());
  };
  const std::string good =
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0.1, -0.05, 0., 0., 0. ]\n"
      "camera_from_world: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
      "   data: [ 0., 1., 0., 0.4, 1., 0., 0., -0.1, 0., 0., -1., 1.8, 0., 0., 0., 1. ]\n";
  {
    const LoadResult r = with_cal(good);
    std::string all;
    for (const auto& e : r.errors) all += e.format() + "\n";
    ASSERT_TRUE(r.ok()) << all;
    EXPECT_EQ(r.config->camera_calibration.intrinsics.fx, 500.0);
    EXPECT_EQ(r.config->camera_calibration.intrinsics.dist[0], 0.1);
  }
  std::string no_k = good;
  no_k.replace(no_k.find("camera_matrix"), 13, "kamera_matrix");
  expect_error(with_cal(no_k), "camera.calibration_file", 4, 21);
  std::string bad_rot = good;
  bad_rot.replace(bad_rot.find("0., 1., 0., 0.4"), 15, "1., 1., 0., 0.4");
  expect_error(with_cal(bad_rot), "camera.calibration_file", 4);
  std::string neg_f = good;
  neg_f.replace(neg_f.find("500., 0., 320."), 4, "-500");
  expect_error(with_cal(neg_f), "camera.calibration_file", 4);
  expect_error(with_cal("this is not FileStorage"), "camera.calibration_file", 4);
  fs::remove(d / "calibration" / "cam.yaml");
  write(d / "c.yaml",
        "cell: {name: t}\ncamera:\n  source: synthetic\n  calibration_file: calibration/none.yaml\n"
        "kinect: {enabled: false}\nwatchdog: {kinect: {required: false}}\n");
  expect_error(load_file((d / "c.yaml").string()), "camera.calibration_file", 4);
}

TEST(Config, SR09_KinectExtrinsicsFileOrInlineNotBoth) {
  const fs::path d = temp_dir();
  write(d / "k.yaml",
        "%YAML:1.0\n---\nworld_from_kinect: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
        "   data: [ 0., 0., 1., -1.5, -1., 0., 0., 0., 0., -1., 0., 1.0, 0., 0., 0., 1. ]\n");
  write(d / "c.yaml",
        "cell: {name: t}\ncamera: {enabled: false}\nwatchdog: {camera: {required: false}}\n"
        "kinect:\n  source: {kind: synthetic}\n  extrinsics_file: k.yaml\n");
  const LoadResult ok = load_file((d / "c.yaml").string());
  std::string all;
  for (const auto& e : ok.errors) all += e.format() + "\n";
  ASSERT_TRUE(ok.ok()) << all;
  EXPECT_EQ(ok.config->kinect.extrinsics.world_from_kinect[3], -1.5);
  write(d / "c2.yaml",
        "cell: {name: t}\ncamera: {enabled: false}\nwatchdog: {camera: {required: false}}\n"
        "kinect:\n  source: {kind: synthetic}\n  extrinsics_file: k.yaml\n"
        "  extrinsics: {world_from_kinect: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n");
  expect_error(load_file((d / "c2.yaml").string()), "kinect.extrinsics_file", 6);
}

TEST(Config, SR09_DriverParamsValidatedWithTheirKeys) {
  // camera.validate() and kinect::validate() report their own key paths.
  const fs::path d = temp_dir();
  write(d / "c.yaml",
        "cell: {name: t}\ncamera:\n  source: synthetic\n  morphology: {kernel_px: 4}\n"
        "kinect:\n  source: {kind: synthetic}\n  intrinsics: {fx_px: -3}\n");
  const LoadResult r = load_file((d / "c.yaml").string());
  ASSERT_FALSE(r.ok());
  bool cam = false;
  bool kin = false;
  for (const auto& e : r.errors) {
    if (e.key.rfind("camera.", 0) == 0) cam = true;
    if (e.key == "kinect.intrinsics.fx_px") {
      kin = true;
      EXPECT_EQ(e.line, 7);
    }
  }
  EXPECT_TRUE(cam);
  EXPECT_TRUE(kin);
}

TEST(Config, SR09_AllErrorsOfAFileAreReported) {
  const LoadResult r = load_text("danger: {rho_m: x, f_arm_mps: y}\nfoo: 1\n");
  ASSERT_FALSE(r.ok());
  EXPECT_GE(r.errors.size(), 3U);
  EXPECT_FALSE(r.config.has_value()) << "a rejected config yields nothing to start";
}

// ---- the parameter tables (core/param_table.hpp) ---------------------------------------------

/// YAML that sets a dotted key to a value: "a.b.c" -> "a: {b: {c: VALUE}}".
std::string nested(const std::string& key, const std::string& value) {
  std::string open;
  std::string close;
  std::size_t start = 0;
  for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    open += key.substr(start, dot - start) + ": {";
    close += "}";
    start = dot + 1;
  }
  return open + key.substr(start) + ": " + value + close + "\n";
}

TEST(ConfigTables, SR09_EveryKeyOfTheTableIsReadAndReportedAtItsKey) {
  // A mapping where a value belongs is wrong for every kind of key; each row must say so at
  // its own key, which proves the loader reads every row of the table.
  std::size_t rows = 0;
  CellConfig c;
  core::for_each_param(kCellTable, &c, [&](const core::Param& r, void*) {
    ++rows;
    const std::string text =
        (std::string(r.key) == "cell.name" ? std::string() : std::string("cell: {name: t}\n")) + nested(r.key, "{wrong: 1}");
    const LoadResult res = load_string(text, "k.yaml", ".");
    ASSERT_FALSE(res.ok()) << r.key;
    bool at_key = false;
    for (const auto& e : res.errors) at_key = at_key || e.key == r.key || e.key.rfind(std::string(r.key) + "[", 0) == 0;
    std::string all;
    for (const auto& e : res.errors) all += e.format() + "\n";
    EXPECT_TRUE(at_key) << r.key << " was not read:\n" << all;
  });
  EXPECT_GT(rows, 150U);
}

TEST(ConfigTables, SR09_RangesComeFromTheTableWithTheValue) {
  const LoadResult r = load_text("danger: {rho_m: 20}\nloop: {priority: 0}\nlink: {diagnostics_period_ms: 5}\n");
  ASSERT_FALSE(r.ok());
  std::string all;
  for (const auto& e : r.errors) all += e.format() + "\n";
  EXPECT_NE(all.find("danger.rho_m: must be in [0.05, 10] m, got 20"), std::string::npos) << all;
  EXPECT_NE(all.find("loop.priority: must be in [1, 99], got 0"), std::string::npos) << all;
  EXPECT_NE(all.find("link.diagnostics_period_ms: must be 0 (off) or in [10, 60000] ms, got 5"), std::string::npos)
      << all;
}

TEST(ConfigTables, SR09_DefaultsAreInsideTheirRanges) {
  CellConfig c;
  EXPECT_TRUE(core::check_table(kCellTable, &c).ok());
  EXPECT_TRUE(core::validate(c.supervisor).ok());
  EXPECT_TRUE(rt::validate(c.loop).ok());
  EXPECT_TRUE(c.camera.validate().ok());
  EXPECT_TRUE(link::validate(c.link).ok());
  EXPECT_TRUE(robot::validate(c.robot).ok());
}

TEST(ConfigTables, EveryEnumNameParsesBackToItsValue) {
  CellConfig c;
  std::size_t enums = 0;
  core::for_each_param(kCellTable, &c, [&](const core::Param& r, void*) {
    if (r.type != core::ParamType::kEnum) return;
    ++enums;
    for (std::size_t i = 0; i < r.names->count; ++i) {
      std::int64_t v = -1;
      ASSERT_TRUE(r.names->parse(r.names->entries[i].name, v)) << r.key;
      EXPECT_EQ(v, r.names->entries[i].value);
      EXPECT_STREQ(r.names->name_of(v), r.names->entries[i].name);
    }
    std::int64_t v = 0;
    EXPECT_FALSE(r.names->parse("no-such-name", v));
  });
  EXPECT_GE(enums, 8U);
}

TEST(ConfigTables, SR09_ReferenceMdMatchesTheCodeAndTheShippedCell) {
  // config/REFERENCE.md is generated from the tables and the shipped config/cell.yaml; when
  // either changes, regenerate it:  cellguard check-config --print-reference > config/REFERENCE.md
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  std::ifstream f(std::string(src) + "/config/REFERENCE.md");
  ASSERT_TRUE(f.good()) << "config/REFERENCE.md is missing";
  std::stringstream committed;
  committed << f.rdbuf();
  const std::string generated = reference_markdown();
  EXPECT_EQ(committed.str(), generated)
      << "config/REFERENCE.md differs from the code: run `cellguard check-config --print-reference > "
         "config/REFERENCE.md` and commit it";
  // Every key of the tables is in it.
  CellConfig c;
  core::for_each_param(kCellTable, &c, [&](const core::Param& r, void*) {
    EXPECT_NE(generated.find(std::string("`") + r.key + "`"), std::string::npos) << r.key;
  });
}

TEST(Config, MissingFileIsAnError) {
  const LoadResult r = load_file("/nonexistent/cell.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors[0].file, "/nonexistent/cell.yaml");
}

}  // namespace
}  // namespace cellguard::config
