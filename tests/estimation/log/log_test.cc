#include "bcm/estimation/log/log.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

using perception::BodyBehavior;
using perception::Coco18;
using perception::HandBehavior;
using perception::Skeleton2D;

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

bool FileExists(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

LogHeader MakeHeader(int num_beams) {
  LogHeader header;
  header.source = "log_test \"quoted\"\n\u00e9t\u00e9 \\ tab\t";
  LaserSetup laser;
  laser.angle_min_rad = -0.1;
  laser.angle_increment_rad = 0.1;
  laser.num_beams = num_beams;
  laser.range_max_m = 8.0;
  laser.T_base_laser = Pose2(0.1, -0.0, 0.3);
  header.laser = laser;
  CameraSetup camera;
  camera.fx_px = 525.123456789;
  camera.T_base_camera = Pose2(0.05, 0.0, M_PI);
  header.camera = camera;
  return header;
}

Skeleton2D MakeSkeleton(double offset) {
  Skeleton2D s;
  for (int k = 0; k < perception::kNumCoco18; ++k) {
    s.keypoints[k].p = Eigen::Vector2d(100.0 + 0.1 * k + offset, 200.0 + 1e-300 * k);
    s.keypoints[k].confidence = (k % 3) / 3.0;  // 0 (missing), 1/3, 2/3
  }
  s.Set(Coco18::kNeck, {320.5, 140.25}, 1.0);
  return s;
}

// A log holding every record type, with values whose decimal text is
// awkward (0.1, 1e-300, 123456.789012345, subnormals, -0.0, pi).
Log MakeLog() {
  Log log;
  log.header = MakeHeader(3);
  OdometryRecord odom;
  odom.t = 0.1;
  odom.T_odom_base = Pose2(123456.789012345, -1e-300, M_PI);
  odom.v_mps = -0.0;
  odom.omega_radps = 5e-324;
  log.records.push_back(odom);
  ScanRecord scan;
  scan.scan.t = 0.1;  // equal times are allowed
  scan.scan.angle_min_rad = -0.1;
  scan.scan.angle_increment_rad = 0.1;
  scan.scan.range_min_m = 0.02;
  scan.scan.range_max_m = 8.0;
  scan.scan.ranges_m = {0.1, 8.0, 1.0 / 3.0};
  log.records.push_back(scan);
  CameraRecord camera;
  camera.t = 0.30000000000000004;
  camera.people = {MakeSkeleton(0.0), MakeSkeleton(0.7)};
  log.records.push_back(camera);
  CameraRecord empty_camera;
  empty_camera.t = 0.4;
  log.records.push_back(empty_camera);
  GroundTruthRecord truth;
  truth.t = 1e6 + 0.1;
  truth.T_map_base = Pose2(2.0, 3.0, -M_PI / 2);
  PersonTruth a;
  a.id = 7;
  a.p_map = {1.5, -2.25};
  a.v_map = {0.1, 1e-300};
  a.heading_rad = 123456.789012345;
  a.body = BodyBehavior::kPickUp;
  a.hand = HandBehavior::kPhone;
  a.walking = false;
  PersonTruth b;
  b.id = -3;
  b.body = BodyBehavior::kSit;
  b.hand = HandBehavior::kClap;
  b.walking = true;
  truth.people = {a, b};
  log.records.push_back(truth);
  return log;
}

// ---------------------------------------------------------------------------
// Round trip

TEST(Log, RoundTripOfEveryRecordTypeEqualsTheOriginal) {
  const Log log = MakeLog();
  const std::string path = testing::TempDir() + "/all.jsonl";
  WriteLog(path, log);
  LogReadSummary summary;
  const Log read = ReadLog(path, {}, &summary);
  EXPECT_TRUE(read == log);
  EXPECT_EQ(read.records.size(), 5u);
  EXPECT_EQ(summary.records, 5u);
  EXPECT_EQ(summary.lines, 6u);
  EXPECT_EQ(summary.skipped_malformed + summary.skipped_out_of_order + summary.skipped_blank, 0u);
  // operator== cannot tell -0.0 from 0.0: check the sign survived.
  const auto& odom = std::get<OdometryRecord>(read.records[0]);
  EXPECT_TRUE(std::signbit(odom.v_mps));
  EXPECT_EQ(odom.omega_radps, 5e-324);
}

TEST(Log, WrittenTextUsesTheDocumentedFieldNames) {
  const std::string path = testing::TempDir() + "/names.jsonl";
  WriteLog(path, MakeLog());
  const std::string text = ReadText(path);
  EXPECT_EQ(text.rfind("{\"format\":\"bcm-log\",\"version\":1,\"source\":", 0), 0u);
  for (const char* s : {"\"type\":\"odom\"",
                        "\"type\":\"scan\"",
                        "\"type\":\"camera\"",
                        "\"type\":\"truth\"",
                        "\"T_odom_base\":{\"x_m\":123456.789012345,",
                        "\"v_mps\":-0.0,",
                        "\"ranges_m\":[0.1,8.0,",
                        "\"body\":\"pick_up\",\"hand\":\"phone\",\"walking\":false",
                        "\"num_beams\":3,",
                        "\"people\":[]"}) {
    EXPECT_TRUE(Contains(text, s));
  }
  // One record per line.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 6);
}

TEST(Log, DoublesReadBackBitIdentical) {
  // Awkward values plus many random bit patterns, through one scan.
  std::vector<double> values = {0.1,
                                1e-300,
                                123456.789012345,
                                5e-324,
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::min(),
                                2.0,
                                1e22,
                                M_PI,
                                0.30000000000000004};
  std::mt19937_64 random(42);
  while (values.size() < 5000) {
    const std::uint64_t bits = random();
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof(v));
    if (std::isfinite(v)) values.push_back(std::fabs(v));
  }
  Log log;
  ScanRecord scan;
  scan.scan.angle_increment_rad = 1e-3;
  scan.scan.range_max_m = std::numeric_limits<double>::max();
  scan.scan.ranges_m = values;
  log.records.push_back(scan);
  const std::string path = testing::TempDir() + "/doubles.jsonl";
  WriteLog(path, log);
  const Log read = ReadLog(path);
  ASSERT_EQ(read.records.size(), 1u);
  const auto& ranges = std::get<ScanRecord>(read.records[0]).scan.ranges_m;
  ASSERT_EQ(ranges.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::uint64_t a = 0, b = 0;
    std::memcpy(&a, &values[i], sizeof(a));
    std::memcpy(&b, &ranges[i], sizeof(b));
    ASSERT_EQ(a, b) << "value " << i << " " << values[i];
  }
}

TEST(Log, HeaderOnlyLogRoundTrips) {
  Log log;
  log.header.source = "";
  const std::string path = testing::TempDir() + "/header_only.jsonl";
  WriteLog(path, log);
  LogReadSummary summary;
  const Log read = ReadLog(path, {}, &summary);
  EXPECT_TRUE(read == log);
  EXPECT_FALSE(read.header.laser.has_value());
  EXPECT_FALSE(read.header.camera.has_value());
  EXPECT_TRUE(read.records.empty());
  EXPECT_EQ(summary.lines, 1u);
  EXPECT_EQ(summary.records, 0u);
}

TEST(Log, TenThousandRecordsStreamThroughLogReader) {
  const std::string path = testing::TempDir() + "/long.jsonl";
  {
    LogWriter writer(path, LogHeader{}, 100);
    for (int i = 0; i < 10000; ++i) {
      OdometryRecord odom;
      odom.t = i * 0.01;
      odom.T_odom_base = Pose2(0.001 * i, 0.0, 0.0);
      writer.Write(odom);
    }
    EXPECT_EQ(writer.records_written(), 10000u);
    writer.Close();
  }
  LogReader reader(path);
  int count = 0;
  while (auto record = reader.Next()) {
    const auto* odom = std::get_if<OdometryRecord>(&*record);
    ASSERT_NE(odom, nullptr);
    ASSERT_EQ(odom->t, count * 0.01);
    ASSERT_EQ(odom->T_odom_base.x(), 0.001 * count);
    ++count;
  }
  EXPECT_EQ(count, 10000);
  EXPECT_EQ(reader.summary().records, 10000u);
  EXPECT_EQ(reader.summary().lines, 10001u);
  EXPECT_FALSE(reader.Next().has_value());  // stays at the end
}

TEST(Log, ReadsGzipCompressedLogs) {
  const std::string path = testing::TempDir() + "/gz.jsonl";
  const Log log = MakeLog();
  WriteLog(path, log);
  ASSERT_EQ(std::system(("gzip -f '" + path + "'").c_str()), 0);
  EXPECT_TRUE(ReadLog(path + ".gz") == log);
}

// ---------------------------------------------------------------------------
// Strict reading: each malformed case names path, line and field.

const char kHeader[] =
    R"({"format":"bcm-log","version":1,"source":"test","laser":{"angle_min_rad":-0.1,)"
    R"("angle_increment_rad":0.1,"num_beams":3,"range_min_m":0.02,"range_max_m":8.0,)"
    R"("range_noise_sd_m":0.01,"rate_hz":10.0,"T_base_laser":{"x_m":0.0,"y_m":0.0,)"
    R"("theta_rad":0.0},"height_m":0.3}})";

std::string Odom(const std::string& t, const std::string& extra = "") {
  return R"({"type":"odom","t":)" + t +
         R"(,"T_odom_base":{"x_m":1.0,"y_m":2.0,"theta_rad":0.5},"v_mps":0.2,"omega_radps":0.0)" +
         extra + "}";
}

std::string Scan(const std::string& t,
                 const std::string& ranges = "[1.0,2.0,8.0]",
                 const std::string& increment = "0.1") {
  return R"({"type":"scan","t":)" + t + R"(,"angle_min_rad":-0.1,"angle_increment_rad":)" +
         increment + R"(,"range_min_m":0.02,"range_max_m":8.0,"ranges_m":)" + ranges + "}";
}

std::string Keypoints(int count, const std::string& confidence = "0.5") {
  std::string out = "[";
  for (int i = 0; i < count; ++i) {
    if (i > 0) out += ",";
    out += (i % 3 == 2) ? (i == 2 ? confidence : "0.5") : std::to_string(10 + i);
  }
  return out + "]";
}

std::string Camera(const std::string& t, const std::string& keypoints) {
  return R"({"type":"camera","t":)" + t + R"(,"people":[{"keypoints":)" + Keypoints(54) +
         R"(},{"keypoints":)" + keypoints + "}]}";
}

std::string Truth(const std::string& t, const std::string& people) {
  return R"({"type":"truth","t":)" + t +
         R"(,"T_map_base":{"x_m":0.0,"y_m":0.0,"theta_rad":0.0},"people":[)" + people + "]}";
}

std::string Person(int id, const std::string& body = "stand") {
  return R"({"id":)" + std::to_string(id) +
         R"(,"p_map_m":[1.0,2.0],"v_map_mps":[0.0,0.0],"heading_rad":0.0,"body":")" + body +
         R"(","hand":"wave","walking":false})";
}

struct BadCase {
  std::string name;
  std::string content;
  std::size_t line;
  std::string field;
  std::string message_part;
};

void ExpectParseError(const BadCase& c) {
  SCOPED_TRACE(c.name);
  const std::string path = testing::WriteTempFile(c.name + ".jsonl", c.content);
  try {
    (void)ReadLog(path);
    ADD_FAILURE() << "no ParseError for " << c.name;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_TRUE(Contains(e.message(), c.message_part));
    EXPECT_TRUE(Contains(std::string(e.what()), path));
  }
}

TEST(LogReader, ValidFixturesOfTheseTestsRead) {
  // The builders below are valid unless tampered with: otherwise the bad
  // cases would pass for the wrong reason.
  const std::string content = std::string(kHeader) + "\n" + Odom("1.0") + "\n" + Scan("1.5") +
                              "\n" + Camera("2.0", Keypoints(54)) + "\n" +
                              Truth("2.5", Person(1) + "," + Person(2)) + "\n";
  const Log log = ReadLog(testing::WriteTempFile("valid.jsonl", content));
  ASSERT_EQ(log.records.size(), 4u);
  EXPECT_EQ(log.header.laser->num_beams, 3);
  EXPECT_EQ(std::get<CameraRecord>(log.records[2]).people.size(), 2u);
  EXPECT_EQ(std::get<CameraRecord>(log.records[2]).people[1].keypoints[1].p.y(), 14.0);
  EXPECT_EQ(std::get<GroundTruthRecord>(log.records[3]).people[1].hand, HandBehavior::kWave);
}

TEST(LogReader, RejectsMalformedRecordsNamingLineAndField) {
  const std::string h = std::string(kHeader) + "\n";
  const std::string ok = Odom("1.0") + "\n";
  const std::vector<BadCase> cases = {
      {"unknown_key",
       h + ok + Odom("2.0", R"(,"speed":1.0)") + "\n",
       3,
       "speed",
       "unknown key 'speed' (known: type, t, T_odom_base, v_mps, omega_radps)"},
      {"unknown_nested_key",
       h + R"({"type":"odom","t":1.0,"T_odom_base":{"x_m":1.0,"y_m":2.0,"theta":0.5},)"
           R"("v_mps":0.2,"omega_radps":0.0})"
           "\n",
       2,
       "T_odom_base.theta",
       "unknown key 'theta' (known: x_m, y_m, theta_rad)"},
      {"missing_key",
       h + R"({"type":"odom","t":1.0,"T_odom_base":{"x_m":1.0,"y_m":2.0,"theta_rad":0.5},)"
           R"("omega_radps":0.0})"
           "\n",
       2,
       "v_mps",
       "missing"},
      {"missing_type",
       h + R"({"t":1.0})"
           "\n",
       2,
       "type",
       "missing"},
      {"unknown_type",
       h + R"({"type":"imu","t":1.0})"
           "\n",
       2,
       "type",
       "unknown record type \"imu\" (known: odom, scan, camera, truth)"},
      {"wrong_type_string", h + Odom("\"1.0\"") + "\n", 2, "t", "expected a number, got string"},
      {"wrong_type_bool", h + Odom("true") + "\n", 2, "t", "expected a number, got boolean"},
      {"wrong_type_array",
       h + Scan("1.0", "{\"a\":1}") + "\n",
       2,
       "ranges_m",
       "expected an array, got object"},
      {"overflowing_number", h + ok + Odom("1e999") + "\n", 3, "t", "number overflow"},
      {"nan_literal", h + Odom("NaN") + "\n", 2, "t", "not valid JSON"},
      {"range_not_a_number",
       h + Scan("1.0", "[1.0,null,2.0]") + "\n",
       2,
       "ranges_m[1]",
       "expected a number, got null"},
      {"keypoints_too_short",
       h + Camera("1.0", Keypoints(53)) + "\n",
       2,
       "people[1].keypoints",
       "has 53 numbers, expected 54"},
      {"keypoints_too_long",
       h + Camera("1.0", Keypoints(57)) + "\n",
       2,
       "people[1].keypoints",
       "has 57 numbers, expected 54"},
      {"confidence_above_one",
       h + Camera("1.0", Keypoints(54, "1.5")) + "\n",
       2,
       "people[1].keypoints",
       "keypoint nose confidence 1.5 is outside [0, 1]"},
      {"confidence_negative",
       h + Camera("1.0", Keypoints(54, "-0.1")) + "\n",
       2,
       "people[1].keypoints",
       "outside [0, 1]"},
      {"scan_increment_negative",
       h + Scan("1.0", "[1.0,2.0,8.0]", "-0.1") + "\n",
       2,
       "angle_increment_rad",
       "must be finite and > 0"},
      {"scan_range_negative",
       h + Scan("1.0", "[1.0,-2.0,8.0]") + "\n",
       2,
       "ranges_m[1]",
       "must be finite and >= 0"},
      {"scan_beam_count",
       h + ok + Scan("1.0", "[1.0,2.0]") + "\n",
       3,
       "ranges_m",
       "scan has 2 beams but the header's laser.num_beams is 3"},
      {"time_backwards",
       h + ok + Odom("2.0") + "\n" + Scan("1.5") + "\n",
       4,
       "t",
       "time 1.5 s is earlier than the previous record's 2 s (line 3)"},
      {"truncated_last_line",
       h + ok + Scan("2.0").substr(0, Scan("2.0").size() - 6),
       3,
       "ranges_m[1]",
       "truncated line?"},
      {"truncated_without_brace",
       h + ok + Odom("2.0").substr(0, Odom("2.0").size() - 1) + "\n",
       3,
       "omega_radps",
       "not valid JSON"},
      {"duplicate_key", h + Odom("1.0", R"(,"t":2.0)") + "\n", 2, "t", "duplicate key 't'"},
      {"trailing_garbage", h + Odom("1.0") + " x\n", 2, "", "not valid JSON"},
      {"id_out_of_int_range",
       h +
           Truth("1.0",
                 R"({"id":99999999999,"p_map_m":[1.0,2.0],"v_map_mps":[0.0,0.0],)"
                 R"("heading_rad":0.0,"body":"sit","hand":"none","walking":false})") +
           "\n",
       2,
       "people[0].id",
       "out of range"},
      {"not_an_object", h + "[1,2,3]\n", 2, "", "expected a record object"},
      {"theta_out_of_range",
       h + R"({"type":"odom","t":1.0,"T_odom_base":{"x_m":1.0,"y_m":2.0,"theta_rad":4.0},)"
           R"("v_mps":0.2,"omega_radps":0.0})"
           "\n",
       2,
       "T_odom_base.theta_rad",
       "outside [-pi, pi]"},
      {"unknown_body_behavior",
       h + Truth("1.0", Person(1, "lie")) + "\n",
       2,
       "people[0].body",
       "unknown body behavior 'lie' (known: stand, sit, pick_up)"},
      {"duplicate_person_id",
       h + Truth("1.0", Person(4) + "," + Person(4)) + "\n",
       2,
       "people[1].id",
       "appears twice"},
      {"person_id_not_integer",
       h +
           Truth("1.0",
                 R"({"id":1.5,"p_map_m":[1.0,2.0],"v_map_mps":[0.0,0.0],)"
                 R"("heading_rad":0.0,"body":"sit","hand":"none","walking":false})") +
           "\n",
       2,
       "people[0].id",
       "expected an integer"},
      {"person_position_size",
       h +
           Truth("1.0",
                 R"({"id":1,"p_map_m":[1.0],"v_map_mps":[0.0,0.0],)"
                 R"("heading_rad":0.0,"body":"sit","hand":"none","walking":false})") +
           "\n",
       2,
       "people[0].p_map_m",
       "has 1 numbers, expected 2"},
      {"odometry_beyond_the_coordinate_limit",
       h + ok +
           R"({"type":"odom","t":2.0,"T_odom_base":{"x_m":1e19,"y_m":2.0,"theta_rad":0.5},)"
           R"("v_mps":0.2,"omega_radps":0.0})"
           "\n",
       3,
       "T_odom_base.x_m",
       "value 1e+19 is beyond the coordinate limit of +-1000000 m"},
      {"person_beyond_the_coordinate_limit",
       h +
           Truth("1.0",
                 R"({"id":1,"p_map_m":[1.0,-2e6],"v_map_mps":[0.0,0.0],)"
                 R"("heading_rad":0.0,"body":"sit","hand":"none","walking":false})") +
           "\n",
       2,
       "people[0].p_map_m[1]",
       "beyond the coordinate limit"},
      {"walking_not_bool",
       h +
           Truth("1.0",
                 R"({"id":1,"p_map_m":[1.0,2.0],"v_map_mps":[0.0,0.0],)"
                 R"("heading_rad":0.0,"body":"sit","hand":"none","walking":1})") +
           "\n",
       2,
       "people[0].walking",
       "expected true or false"},
  };
  for (const BadCase& c : cases) ExpectParseError(c);
}

TEST(LogReader, RejectsBadHeaders) {
  const std::string ok = Odom("1.0") + "\n";
  const std::vector<BadCase> cases = {
      {"empty_file", "", 0, "format", "empty file"},
      {"only_blank_lines", "\n  \n", 0, "format", "only blank lines"},
      {"header_missing", ok + ok, 1, "format", "missing: the first line must be the header"},
      {"other_format",
       R"({"format":"rosbag","version":1,"source":""})"
       "\n" +
           ok,
       1,
       "format",
       "is not \"bcm-log\""},
      {"format_not_string",
       R"({"format":1,"version":1,"source":""})"
       "\n",
       1,
       "format",
       "not a bcm log"},
      {"unknown_version",
       R"({"format":"bcm-log","version":2,"source":""})"
       "\n" +
           ok,
       1,
       "version",
       "log format version 2 is not supported: this reader knows version 1"},
      {"version_missing",
       R"({"format":"bcm-log","source":""})"
       "\n",
       1,
       "version",
       "missing"},
      {"source_missing",
       R"({"format":"bcm-log","version":1})"
       "\n",
       1,
       "source",
       "missing"},
      {"unknown_header_key",
       R"({"format":"bcm-log","version":1,"source":"","lasers":{}})"
       "\n",
       1,
       "lasers",
       "unknown key 'lasers' (known: format, version, source, laser, camera)"},
      {"header_not_json", "{\"format\":\"bcm-log\",\n", 1, "format", "not valid JSON"},
      {"laser_bad_beams",
       R"({"format":"bcm-log","version":1,"source":"","laser":{"angle_min_rad":-0.1,)"
       R"("angle_increment_rad":0.1,"num_beams":0,"range_min_m":0.02,"range_max_m":8.0,)"
       R"("range_noise_sd_m":0.01,"rate_hz":10.0,"T_base_laser":{"x_m":0.0,"y_m":0.0,)"
       R"("theta_rad":0.0},"height_m":0.3}})"
       "\n",
       1,
       "laser.num_beams",
       "must be >= 1"},
      {"laser_beams_not_integer",
       R"({"format":"bcm-log","version":1,"source":"","laser":{"angle_min_rad":-0.1,)"
       R"("angle_increment_rad":0.1,"num_beams":3.5,"range_min_m":0.02,"range_max_m":8.0,)"
       R"("range_noise_sd_m":0.01,"rate_hz":10.0,"T_base_laser":{"x_m":0.0,"y_m":0.0,)"
       R"("theta_rad":0.0},"height_m":0.3}})"
       "\n",
       1,
       "laser.num_beams",
       "expected an integer"},
      {"camera_missing_field",
       R"({"format":"bcm-log","version":1,"source":"","camera":{"width_px":640,)"
       R"("height_px":480,"fx_px":525.0,"fy_px":525.0,"cx_px":319.5,"cy_px":239.5,)"
       R"("rate_hz":5.0,"height_m":0.8}})"
       "\n",
       1,
       "camera.T_base_camera",
       "missing"},
      {"camera_zero_focal",
       R"({"format":"bcm-log","version":1,"source":"","camera":{"width_px":640,)"
       R"("height_px":480,"fx_px":0.0,"fy_px":525.0,"cx_px":319.5,"cy_px":239.5,)"
       R"("rate_hz":5.0,"T_base_camera":{"x_m":0.0,"y_m":0.0,"theta_rad":0.0},"height_m":0.8}})"
       "\n",
       1,
       "camera.fx_px",
       "must be finite and > 0"},
  };
  for (const BadCase& c : cases) ExpectParseError(c);
}

TEST(LogReader, RefusesMissingFilesAndDirectories) {
  EXPECT_THROW(ReadLog(testing::TempDir() + "/no_such.jsonl"), InputError);
  EXPECT_THROW(ReadLog(testing::TempDir()), InputError);
}

TEST(LogReader, LenientModeSkipsAndCountsEachReason) {
  const std::string content = std::string(kHeader) + "\n" +  // line 1
                              Odom("1.0") + "\n" +           // 2: read
                              "{\"type\":\"odom\"\n" +       // 3: malformed (truncated)
                              Scan("2.0") + "\n" +           // 4: read
                              "\n" +                         // 5: blank
                              Odom("1.5") + "\n" +           // 6: out of order
                              "   \t\n" +                    // 7: blank
                              Odom("2.0") + "\n" +           // 8: read (equal time is fine)
                              R"({"type":"imu","t":3.0})"
                              "\n" +  // 9: malformed
                              Scan("3.0", "[1.0]") +
                              "\n" +                      // 10: malformed (beam count)
                              Odom("0.5") + "\n" +        // 11: out of order
                              Odom("3.5").substr(0, 40);  // 12: truncated last line
  const std::string path = testing::WriteTempFile("lenient.jsonl", content);
  LogReadOptions options;
  options.lenient = true;
  LogReadSummary summary;
  const Log log = ReadLog(path, options, &summary);
  ASSERT_EQ(log.records.size(), 3u);
  EXPECT_EQ(RecordTime(log.records[0]), 1.0);
  EXPECT_EQ(RecordTime(log.records[1]), 2.0);
  EXPECT_EQ(RecordTime(log.records[2]), 2.0);
  EXPECT_EQ(summary.lines, 12u);
  EXPECT_EQ(summary.records, 3u);
  EXPECT_EQ(summary.skipped_malformed, 4u);
  EXPECT_EQ(summary.skipped_out_of_order, 2u);
  EXPECT_EQ(summary.skipped_blank, 2u);
  const std::string report = summary.BriefReport();
  EXPECT_TRUE(Contains(report, "12 lines"));
  EXPECT_TRUE(Contains(report, "3 records"));
  EXPECT_TRUE(Contains(report, "4 malformed"));
  EXPECT_TRUE(Contains(report, "2 out of order"));
  EXPECT_TRUE(Contains(report, "2 blank"));

  // The same file read strictly stops at the first bad line.
  try {
    (void)ReadLog(path);
    ADD_FAILURE() << "strict reading accepted a malformed line";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
  }
}

TEST(LogReader, AcceptsCrlfLineEndings) {
  const std::string content = std::string(kHeader) + "\r\n" + Odom("1.0") + "\r\n";
  const Log log = ReadLog(testing::WriteTempFile("crlf.jsonl", content));
  ASSERT_EQ(log.records.size(), 1u);
  EXPECT_EQ(RecordTime(log.records[0]), 1.0);
}

TEST(LogReader, BlankLinesAreAllowedAndCountedInStrictMode) {
  const std::string content = std::string(kHeader) + "\n\n" + Odom("1.0") + "\n\n";
  LogReadSummary summary;
  const Log log = ReadLog(testing::WriteTempFile("blank.jsonl", content), {}, &summary);
  EXPECT_EQ(log.records.size(), 1u);
  EXPECT_EQ(summary.skipped_blank, 2u);
  EXPECT_EQ(summary.lines, 4u);
}

TEST(LogReader, LenientModeStillRefusesABadHeader) {
  LogReadOptions options;
  options.lenient = true;
  const std::string path = testing::WriteTempFile("lenient_header.jsonl",
                                                  R"({"format":"bcm-log","version":9,"source":""})"
                                                  "\n");
  try {
    (void)ReadLog(path, options);
    ADD_FAILURE() << "lenient reading accepted version 9";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_EQ(e.field(), "version");
    EXPECT_TRUE(Contains(e.message(), "version 9"));
  }
  EXPECT_THROW(ReadLog(testing::WriteTempFile("lenient_empty.jsonl", ""), options), ParseError);
}

TEST(LogReadOptions, DefaultsAreValidAndStrict) {
  LogReadOptions options;
  std::string why = "unchanged";
  EXPECT_TRUE(options.IsValid(&why));
  EXPECT_FALSE(options.lenient);
}

// ---------------------------------------------------------------------------
// Writer

TEST(LogWriter, RejectedRecordLeavesFileReadableAndWriterUsable) {
  const std::string path = testing::TempDir() + "/reject.jsonl";
  const LogHeader header = MakeHeader(3);
  LogWriter writer(path, header);
  OdometryRecord first;
  first.t = 1.0;
  writer.Write(first);

  ScanRecord bad_scan;
  bad_scan.scan.t = 2.0;
  bad_scan.scan.angle_increment_rad = 0.1;
  bad_scan.scan.range_max_m = 8.0;
  bad_scan.scan.ranges_m = {1.0, std::nan(""), 2.0};
  try {
    writer.Write(bad_scan);
    ADD_FAILURE() << "NaN range accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "ranges_m[1]"));
    EXPECT_TRUE(Contains(std::string(e.what()), path));
  }
  bad_scan.scan.ranges_m = {1.0, 2.0};
  try {
    writer.Write(bad_scan);
    ADD_FAILURE() << "wrong beam count accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "num_beams is 3"));
  }
  CameraRecord bad_camera;
  bad_camera.t = 2.0;
  bad_camera.people.resize(1);
  bad_camera.people[0].keypoints[4].confidence = 1.01;
  try {
    writer.Write(bad_camera);
    ADD_FAILURE() << "confidence 1.01 accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "people[0].keypoints"));
    EXPECT_TRUE(Contains(std::string(e.what()), "r_wrist"));
  }
  GroundTruthRecord bad_truth;
  bad_truth.t = 2.0;
  bad_truth.people.resize(1);
  bad_truth.people[0].body = static_cast<BodyBehavior>(9);
  EXPECT_THROW(writer.Write(bad_truth), InputError);
  OdometryRecord earlier;
  earlier.t = 0.5;
  try {
    writer.Write(earlier);
    ADD_FAILURE() << "time going backwards accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "earlier than the previous record's 1 s"));
  }
  OdometryRecord infinite;
  infinite.t = 3.0;
  infinite.v_mps = HUGE_VAL;
  EXPECT_THROW(writer.Write(infinite), InputError);
  EXPECT_EQ(writer.records_written(), 1u);

  // A later valid record still works: the rejected 3.0 did not move time on.
  OdometryRecord second;
  second.t = 1.5;
  writer.Write(second);
  EXPECT_EQ(writer.records_written(), 2u);
  writer.Close();
  EXPECT_THROW(writer.Write(second), InputError);  // closed
  writer.Close();                                  // a second Close is a no-op

  const Log log = ReadLog(path);
  ASSERT_EQ(log.records.size(), 2u);
  EXPECT_TRUE(log.header == header);
  EXPECT_TRUE(log.records[0] == LogRecord(first));
  EXPECT_TRUE(log.records[1] == LogRecord(second));
}

TEST(LogWriter, FlushesEveryNRecords) {
  const std::string path = testing::TempDir() + "/flush.jsonl";
  LogWriter writer(path, LogHeader{}, 2);
  // The header is on disk at once: a reader sees a valid empty log.
  EXPECT_EQ(ReadLog(path).records.size(), 0u);
  for (int i = 0; i < 2; ++i) {
    OdometryRecord odom;
    odom.t = i;
    writer.Write(odom);
  }
  EXPECT_EQ(ReadLog(path).records.size(), 2u);  // flushed, not yet closed
  writer.Close();
}

TEST(LogWriter, RefusesBadConstruction) {
  const std::string dir = testing::TempDir();
  EXPECT_THROW(LogWriter(dir + "/no_such_folder/x.jsonl", LogHeader{}), IoError);
  EXPECT_THROW(LogWriter(dir + "/f.jsonl", LogHeader{}, 0), InputError);
  LogHeader header = MakeHeader(0);
  try {
    LogWriter writer(dir + "/bad_header.jsonl", header);
    ADD_FAILURE() << "num_beams 0 accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "laser.num_beams"));
  }
  EXPECT_FALSE(FileExists(dir + "/bad_header.jsonl"));
  header = LogHeader{};
  header.version = 2;
  EXPECT_THROW(LogWriter(dir + "/v2.jsonl", header), InputError);
  header = LogHeader{};
  header.source = std::string("bad \xff utf-8");
  try {
    LogWriter writer(dir + "/utf8.jsonl", header);
    ADD_FAILURE() << "invalid UTF-8 accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "source"));
  }
  EXPECT_FALSE(FileExists(dir + "/utf8.jsonl"));
}

TEST(WriteLog, BadRecordLeavesNoFile) {
  Log log = MakeLog();
  std::get<OdometryRecord>(log.records[0]).t = 10.0;  // after the scan at 0.1
  const std::string path = testing::TempDir() + "/bad.jsonl";
  try {
    WriteLog(path, log);
    ADD_FAILURE() << "out-of-order log accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(std::string(e.what()), "record 1 (scan)"));
  }
  EXPECT_FALSE(FileExists(path));
}

// ---------------------------------------------------------------------------
// Equality and RecordTime: each field takes part.

template <typename T>
void ExpectEachChangeDetected(const T& base, const std::vector<std::function<void(T*)>>& changes) {
  EXPECT_TRUE(base == base);
  for (std::size_t i = 0; i < changes.size(); ++i) {
    T changed = base;
    changes[i](&changed);
    EXPECT_FALSE(changed == base) << "change " << i << " not detected";
  }
}

TEST(LogEquality, LaserSetupComparesEveryField) {
  ExpectEachChangeDetected<LaserSetup>(LaserSetup{},
                                       {[](LaserSetup* l) { l->angle_min_rad += 0.1; },
                                        [](LaserSetup* l) { l->angle_increment_rad *= 2; },
                                        [](LaserSetup* l) { l->num_beams += 1; },
                                        [](LaserSetup* l) { l->range_min_m += 0.01; },
                                        [](LaserSetup* l) { l->range_max_m += 1; },
                                        [](LaserSetup* l) { l->range_noise_sd_m += 0.01; },
                                        [](LaserSetup* l) { l->rate_hz += 1; },
                                        [](LaserSetup* l) { l->T_base_laser = Pose2(0.1, 0, 0); },
                                        [](LaserSetup* l) { l->height_m += 0.1; }});
}

TEST(LogEquality, CameraSetupComparesEveryField) {
  ExpectEachChangeDetected<CameraSetup>(
      CameraSetup{},
      {[](CameraSetup* c) { c->width_px += 1; },
       [](CameraSetup* c) { c->height_px += 1; },
       [](CameraSetup* c) { c->fx_px += 1; },
       [](CameraSetup* c) { c->fy_px += 1; },
       [](CameraSetup* c) { c->cx_px += 1; },
       [](CameraSetup* c) { c->cy_px += 1; },
       [](CameraSetup* c) { c->rate_hz += 1; },
       [](CameraSetup* c) { c->T_base_camera = Pose2(0, 0, 0.1); },
       [](CameraSetup* c) { c->height_m += 0.1; }});
}

TEST(LogEquality, LogHeaderComparesEveryField) {
  ExpectEachChangeDetected<LogHeader>(MakeHeader(3),
                                      {[](LogHeader* h) { h->version += 1; },
                                       [](LogHeader* h) { h->source += "x"; },
                                       [](LogHeader* h) { h->laser.reset(); },
                                       [](LogHeader* h) { h->laser->num_beams += 1; },
                                       [](LogHeader* h) { h->camera.reset(); },
                                       [](LogHeader* h) { h->camera->fx_px += 1; }});
}

TEST(LogEquality, RecordsCompareEveryField) {
  ExpectEachChangeDetected<OdometryRecord>(
      OdometryRecord{},
      {[](OdometryRecord* r) { r->t += 1; },
       [](OdometryRecord* r) { r->T_odom_base = Pose2(0, 1, 0); },
       [](OdometryRecord* r) { r->v_mps += 1; },
       [](OdometryRecord* r) { r->omega_radps += 1; }});
  CameraRecord camera;
  camera.people = {MakeSkeleton(0.0)};
  ExpectEachChangeDetected<CameraRecord>(
      camera,
      {[](CameraRecord* r) { r->t += 1; },
       [](CameraRecord* r) { r->people.push_back(MakeSkeleton(1.0)); },
       [](CameraRecord* r) { r->people[0].keypoints[17].confidence = 0.25; },
       [](CameraRecord* r) { r->people[0].keypoints[0].p.x() += 1; }});
  ExpectEachChangeDetected<PersonTruth>(PersonTruth{},
                                        {[](PersonTruth* p) { p->id += 1; },
                                         [](PersonTruth* p) { p->p_map.x() += 1; },
                                         [](PersonTruth* p) { p->v_map.y() += 1; },
                                         [](PersonTruth* p) { p->heading_rad += 1; },
                                         [](PersonTruth* p) { p->body = BodyBehavior::kSit; },
                                         [](PersonTruth* p) { p->hand = HandBehavior::kEat; },
                                         [](PersonTruth* p) { p->walking = true; }});
  GroundTruthRecord truth;
  truth.people.resize(1);
  ExpectEachChangeDetected<GroundTruthRecord>(
      truth,
      {[](GroundTruthRecord* r) { r->t += 1; },
       [](GroundTruthRecord* r) { r->T_map_base = Pose2(1, 0, 0); },
       [](GroundTruthRecord* r) { r->people.clear(); },
       [](GroundTruthRecord* r) { r->people[0].id = 5; }});
  ExpectEachChangeDetected<Log>(
      MakeLog(),
      {[](Log* l) { l->header.source = "other"; },
       [](Log* l) { l->records.pop_back(); },
       [](Log* l) { std::get<ScanRecord>(l->records[1]).scan.ranges_m[2] = 1.0; }});
}

TEST(LogEquality, RecordTimeOfEachType) {
  const Log log = MakeLog();
  EXPECT_EQ(RecordTime(log.records[0]), 0.1);
  EXPECT_EQ(RecordTime(log.records[1]), 0.1);
  EXPECT_EQ(RecordTime(log.records[2]), 0.30000000000000004);
  EXPECT_EQ(RecordTime(log.records[3]), 0.4);
  EXPECT_EQ(RecordTime(log.records[4]), 1e6 + 0.1);
}

}  // namespace
}  // namespace bcm::estimation
