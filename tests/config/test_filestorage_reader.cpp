// SR-09 / SR-14: the calibration files' own reader (config/src/filestorage_reader.hpp). The
// oracle for the formats is OpenCV's writer: files written by cv::FileStorage in YAML, XML and
// JSON must read back to exactly the values written. Malformed files - among them the inputs
// on which OpenCV 4.6's own parser crashes (NUL in XML) or never returns (a malformed YAML
// flow list), found by fuzzing - are rejected with a reason, promptly.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cellguard/config/config.hpp"
#include "filestorage_reader.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;
using filestorage::Document;
using filestorage::Matrix;

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("cellguard-fsreader-" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

cv::Mat camera_from_world() {
  // A rotation about z by 90 degrees and a translation, as a calibration writes it.
  return (cv::Mat_<double>(4, 4) << 0, 1, 0, 0.428, 1, 0, 0, -0.105, 0, 0, -1, 1.8, 0, 0, 0, 1);
}

/// A calibration written by OpenCV itself in the format its extension names.
void write_with_opencv(const fs::path& p) {
  cv::FileStorage out(p.string(), cv::FileStorage::WRITE);
  ASSERT_TRUE(out.isOpened());
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 551.123456789012345, 0, 319.5, 0, 552.25, 239.75, 0, 0, 1);
  const cv::Mat d = (cv::Mat_<float>(1, 5) << -0.1F, 0.01F, 0.001F, -0.002F, 0.0005F);
  out << "calibration_time" << "Thu 18 Dec 2026"
      << "image_width" << 640 << "image_height" << 480 << "avg_reprojection_error" << 0.21
      << "camera_matrix" << k << "distortion_coefficients" << d << "camera_from_world" << camera_from_world();
}

class OpenCvWritten : public ::testing::TestWithParam<const char*> {};

TEST_P(OpenCvWritten, ReadsBackExactlyWhatOpenCvWrote_SR09) {
  const fs::path p = scratch() / (std::string("cal.") + GetParam());
  write_with_opencv(p);
  // What OpenCV reads from its own file is the oracle for the values.
  cv::FileStorage in(p.string(), cv::FileStorage::READ);
  ASSERT_TRUE(in.isOpened());
  cv::Mat k_cv;
  cv::Mat d_cv;
  in["camera_matrix"] >> k_cv;
  in["distortion_coefficients"] >> d_cv;
  d_cv.convertTo(d_cv, CV_64F);

  Document doc;
  std::string error;
  ASSERT_TRUE(Document::parse(slurp(p), doc, error)) << error;
  Matrix k;
  Matrix d;
  Matrix t;
  ASSERT_TRUE(doc.matrix("camera_matrix", 3, 3, k, error)) << error;
  ASSERT_TRUE(doc.matrix("distortion_coefficients", 0, 0, d, error)) << error;
  ASSERT_TRUE(doc.matrix("camera_from_world", 4, 4, t, error)) << error;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(k.at(r, c), k_cv.at<double>(r, c)) << r << "," << c;
  }
  ASSERT_EQ(d.rows, 1);
  ASSERT_EQ(d.cols, 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(d.data[static_cast<std::size_t>(i)], d_cv.at<double>(0, i)) << i;
  const cv::Mat t_ref = camera_from_world();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_EQ(t.at(r, c), t_ref.at<double>(r, c));
  }
  int w = 0;
  ASSERT_TRUE(doc.integer("image_width", w, error)) << error;
  EXPECT_EQ(w, 640);
  // A string and a real are entries too, but neither an integer nor a matrix.
  EXPECT_FALSE(doc.integer("calibration_time", w, error));
  EXPECT_FALSE(doc.integer("avg_reprojection_error", w, error));
  EXPECT_FALSE(doc.matrix("image_width", 0, 0, k, error));
  EXPECT_NE(error.find("image_width: not an opencv-matrix"), std::string::npos) << error;
  // Wrong expected shape: named with the shape wanted.
  EXPECT_FALSE(doc.matrix("camera_matrix", 4, 4, k, error));
  EXPECT_NE(error.find("must be a 4x4 matrix"), std::string::npos) << error;
  EXPECT_FALSE(doc.matrix("no_such_entry", 0, 0, k, error));
  EXPECT_NE(error.find("no_such_entry: missing"), std::string::npos) << error;
}

TEST_P(OpenCvWritten, TheLoaderTakesTheCalibrationFromIt_SR09) {
  const fs::path dir = scratch();
  const fs::path p = dir / (std::string("loader.") + GetParam());
  write_with_opencv(p);
  const std::string yaml = "cell: {name: t}\ncamera: {enabled: true, source: synthetic, calibration_file: '" +
                           p.filename().string() + "'}\nkinect: {enabled: false}\n"
                           "watchdog: {kinect: {required: false}}\nlink: {security: {enabled: false}}\n";
  const LoadResult r = load_string(yaml, "c.yaml", dir.string());
  std::string all;
  for (const auto& e : r.errors) all += e.format() + "\n";
  ASSERT_TRUE(r.ok()) << all;
  EXPECT_EQ(r.config->camera_calibration.intrinsics.fy, 552.25);
  EXPECT_EQ(r.config->camera_calibration.intrinsics.cy, 239.75);
  EXPECT_EQ(r.config->camera_calibration.intrinsics.dist[4], static_cast<double>(0.0005F));
  EXPECT_EQ(r.config->camera_calibration.intrinsics.width, 640);
  EXPECT_EQ(r.config->camera_calibration.camera_from_world(0, 3), 0.428);
}

INSTANTIATE_TEST_SUITE_P(Formats, OpenCvWritten, ::testing::Values("yaml", "xml", "json"));

/// Parses and expects a rejection whose reason contains `why`; never more than a second.
void expect_rejected(const std::string& text, const std::string& why) {
  Document doc;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = Document::parse(text, doc, error);
  Matrix m;
  const bool read = ok && doc.matrix("m", 0, 0, m, error);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1)) << text;
  EXPECT_FALSE(read) << text;
  EXPECT_NE(error.find(why), std::string::npos) << "error: " << error << "\ninput: " << text;
}

TEST(FileStorageReader, InputsThatBreakOpenCvsParserAreRejectedPromptly_SR14) {
  // tests/fuzz/regressions/calibration/: OpenCV 4.6 dereferences NULL on the first, and never
  // returns on the second (a flow list after a less-indented line).
  std::string nul_xml = "<?xml version=";
  nul_xml += std::string(110, '\0');
  nul_xml += "\"1.0\"?>\n<opencv_storage>\n<image_width>640</image_width>\n</opencv_storage>\n";
  expect_rejected(nul_xml, "NUL byte");
  // (yaml-cpp reads the second as one multi-line scalar `dt`: a file without the matrix.)
  expect_rejected("%YAML:1.0\n---\n# x\n   dt: d\n  ., -2.0 ]\n", "m: missing");
  // Deep nesting is refused by the parser, not by the stack.
  expect_rejected("m: " + std::string(100000, '['), "not a FileStorage YAML/JSON document");
  expect_rejected("<opencv_storage><m><a><b>1</b></a></m></opencv_storage>", "nested deeper");
}

TEST(FileStorageReader, MalformedMatricesAreNamed_SR09) {
  const std::string head = "%YAML:1.0\n---\nm: !!opencv-matrix\n";
  expect_rejected(head + "   rows: 2\n   cols: 2\n   dt: d\n   data: [ 1., 2., 3. ]\n", "m: not an opencv-matrix of");
  expect_rejected(head + "   rows: 17\n   cols: 1\n   dt: d\n   data: [ 1. ]\n", "at most 16x16");
  expect_rejected(head + "   rows: 1\n   cols: 1\n   dt: 3d\n   data: [ 1. ]\n", "at most 16x16");
  expect_rejected(head + "   rows: 1\n   cols: 2\n   dt: d\n   data: [ 1., x ]\n", "data entry 2 is not a number");
  expect_rejected(head + "   rows: 1\n   cols: 2\n   dt: d\n   data: [ 1., .Nan ]\n", "non-finite entry");
  expect_rejected(head + "   rows: 1\n   cols: 1\n   dt: d\n   data: [ \"1\" ]\n", "is not a number");
  expect_rejected(head + "   rows: one\n   cols: 1\n   dt: d\n   data: [ 1. ]\n", "at most 16x16");
  expect_rejected("%YAML:1.0\n---\nm:\n   rows: 1\n   cols: 1\n   dt: d\n   data: [ 1. ]\n", "m: not an opencv-matrix");
  expect_rejected("%YAML:1.0\n---\nm: 1\nm: 2\n", "m: given twice");
  expect_rejected("- 1\n- 2\n", "top level is not a mapping");
  expect_rejected("<opencv_storage><m type_id=\"opencv-matrix\"><rows>1</rows><cols>1</cols><dt>d</dt>"
                  "<data>1 2</data></m></opencv_storage>",
                  "m: not an opencv-matrix of");
  expect_rejected("<opencv_storage><m>&amp;</m></opencv_storage>", "entities");
  expect_rejected("<storage><m>1</m></storage>", "root element must be <opencv_storage>");
  expect_rejected("<opencv_storage><m>1</m></opencv_storage><x/>", "content after");
  expect_rejected("<opencv_storage><m>1</n></opencv_storage>", "expected </m>");
  expect_rejected("<opencv_storage><m type_id=opencv-matrix>1</m></opencv_storage>", "double quotes");
  expect_rejected("<opencv_storage><m>1</m>", "expected an element");
  expect_rejected(std::string(filestorage::kMaxFileBytes + 1, ' '), "larger than");
  // Element types: a float matrix holds floats (as OpenCV reads it), an integer one whole numbers.
  expect_rejected(head + "   rows: 1\n   cols: 1\n   dt: u\n   data: [ 256 ]\n", "does not fit dt u");
  expect_rejected(head + "   rows: 1\n   cols: 1\n   dt: i\n   data: [ 1.5 ]\n", "does not fit dt i");
  expect_rejected(head + "   rows: 1\n   cols: 1\n   dt: f\n   data: [ 1e39 ]\n", "does not fit dt f");
}

TEST(FileStorageReader, AQuotedNumberIsNotANumber_SR09) {
  Document doc;
  std::string error;
  ASSERT_TRUE(Document::parse("w: \"640\"\nh: 480\n", doc, error)) << error;
  int v = 0;
  EXPECT_FALSE(doc.integer("w", v, error));
  EXPECT_TRUE(doc.integer("h", v, error));
  EXPECT_EQ(v, 480);
  ASSERT_TRUE(Document::parse("<opencv_storage><w>\"640\"</w><h> 480 </h></opencv_storage>", doc, error)) << error;
  EXPECT_FALSE(doc.integer("w", v, error));
  EXPECT_TRUE(doc.integer("h", v, error));
  EXPECT_EQ(v, 480);
}

}  // namespace
}  // namespace cellguard::config
