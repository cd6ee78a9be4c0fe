#include "bcm/evaluation/datasets/log_formats.h"

#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

namespace est = bcm::estimation;

// A 4-beam leg_tracker scan line: stamp, frame "laser", -1.0 rad, 0.5 rad
// steps, [0.1, 10] m.
std::string LegLine(double stamp, const std::string& ranges = "1 2 inf nan") {
  return std::to_string(stamp) + " laser -1.0 0.5 0.1 10 4 " + ranges;
}

// A 180-beam FLASER line at time t, reference pose (9, 9, 1), raw
// odometry (x, 0, 0).
std::string FlaserLine(double t, double x) {
  std::string line = "FLASER 180";
  for (int i = 0; i < 180; ++i) line += " 2.5";
  line +=
      " 9 9 1 " + std::to_string(x) + " 0 0 " + std::to_string(t) + " host " + std::to_string(t);
  return line;
}

LogFormat Detect(const std::string& text) {
  return DetectLogFormat(bcm::testing::WriteTempFile("detect.txt", text));
}

// The ParseError message of detecting `text`, "" if none was thrown.
std::string DetectError(const std::string& text) {
  try {
    (void)Detect(text);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(LogFormats, TellsEachFormatByItsFirstMeaningfulLine) {
  EXPECT_EQ(Detect("{\"format\":\"bcm-log\",\"version\":1}\n"), LogFormat::kProject);
  EXPECT_EQ(Detect("\n  \n{\"format\":\"bcm-log\"}\n"), LogFormat::kProject);
  EXPECT_EQ(Detect(FlaserLine(1.0, 0.0) + "\n"), LogFormat::kCarmen);
  EXPECT_EQ(Detect("# a comment\nPARAM robot_front_laser_max 50\n"), LogFormat::kCarmen);
  EXPECT_EQ(Detect("ODOM 0 0 0 0 0 0 1.0 host 1.0\n"), LogFormat::kCarmen);
  EXPECT_EQ(Detect("ROBOTLASER1 0 -1.57 3.14 0.01 81.9 0.01 0 2 1 1 0 0 0 0 0 0 0 0 0 1 h 1\n"),
            LogFormat::kCarmen);
  EXPECT_EQ(Detect("# exported scans\n" + LegLine(1.5) + "\n"), LogFormat::kLegTrackerScans);
  EXPECT_EQ(Detect(LegLine(1.5, "-inf 0 0.3 4e-1") + "\n"), LogFormat::kLegTrackerScans);
}

TEST(LogFormats, TheExtensionDoesNotDecide) {
  // A CARMEN log named .jsonl is CARMEN; a project log named .log is the project's.
  const std::string carmen = bcm::testing::WriteTempFile("named.jsonl", FlaserLine(1.0, 0.0));
  EXPECT_EQ(DetectLogFormat(carmen), LogFormat::kCarmen);
  const std::string project = bcm::testing::WriteTempFile("named.log", "{\"format\":1}\n");
  EXPECT_EQ(DetectLogFormat(project), LogFormat::kProject);
}

TEST(LogFormats, AnUnknownFileNamesItsFirstLineAndTheKnownFormats) {
  const std::string csv = DetectError("t,x,y\n0,1,2\n");
  EXPECT_NE(csv.find("detect.txt:1"), std::string::npos) << csv;
  EXPECT_NE(csv.find("begins 't,x,y'"), std::string::npos) << csv;
  EXPECT_NE(csv.find("CARMEN"), std::string::npos) << csv;
  EXPECT_NE(csv.find("leg_tracker"), std::string::npos) << csv;
  EXPECT_NE(csv.find("JSON Lines"), std::string::npos) << csv;
  // A long line is cut; control bytes are shown as '?'.
  const std::string png = DetectError(std::string("\x89PNG\x1a") + std::string(200, 'a') + "\n");
  EXPECT_NE(png.find("begins '?PNG"), std::string::npos) << png;
  EXPECT_NE(png.find("...'"), std::string::npos) << png;
  EXPECT_EQ(png.find(std::string(61, 'a')), std::string::npos) << png;
  // A leg_tracker-like line whose count n does not match its readings.
  EXPECT_NE(DetectError("1.0 laser -1.0 0.5 0.1 10 5 1 2 3 4\n"), "");
  // A lower-case CARMEN word is no CARMEN message.
  EXPECT_NE(DetectError("flaser 180 1 2\n"), "");
}

TEST(LogFormats, AnEmptyOrCommentOnlyFileIsAClearError) {
  EXPECT_NE(DetectError("").find("the log is empty"), std::string::npos);
  EXPECT_NE(DetectError("\n\n").find("the log is empty"), std::string::npos);
  EXPECT_NE(DetectError("# only\n# comments\n").find("only comment lines (2)"), std::string::npos);
  EXPECT_THROW((void)DetectLogFormat(bcm::testing::TempDir() + "/missing.log"), InputError);
}

TEST(LogFormats, CarmenBecomesOdometryAndScansWithoutTheReferencePose) {
  const std::string path = bcm::testing::WriteTempFile(
      "carmen.log",
      "# test\n" + FlaserLine(1.0, 0.0) + "\n" + FlaserLine(1.1, 0.1) + "\n" +
          FlaserLine(1.05, 0.15) + "\n" + FlaserLine(1.2, 0.3) + "\n");
  const ConvertedLog c = ReadRecordedLog(path);
  EXPECT_EQ(c.format, LogFormat::kCarmen);
  EXPECT_TRUE(c.has_odometry);
  EXPECT_FALSE(c.has_camera);
  EXPECT_EQ(c.SensorsReport(), "laser, odometry; no camera");
  EXPECT_EQ(c.dropped_scans, 1u);  // 1.05 is before 1.1
  ASSERT_TRUE(c.log.header.laser);
  EXPECT_FALSE(c.log.header.camera);
  EXPECT_EQ(c.log.header.laser->num_beams, 180);
  EXPECT_NEAR(c.log.header.laser->angle_min_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(c.log.header.laser->angle_increment_rad, M_PI / 180, 1e-12);
  EXPECT_NEAR(c.log.header.laser->rate_hz, 1.0 / 0.1, 1e-6);  // the kept scans 0.1 s apart
  ASSERT_EQ(c.log.records.size(), 6u);
  for (std::size_t i = 0; i < 6; i += 2) {
    const auto& o = std::get<est::OdometryRecord>(c.log.records[i]);
    const auto& s = std::get<est::ScanRecord>(c.log.records[i + 1]);
    EXPECT_EQ(o.t, s.scan.t);
    // The raw odometry, never the reference pose (9, 9, 1).
    EXPECT_NEAR(o.T_odom_base.y(), 0.0, 1e-12);
    EXPECT_NEAR(o.T_odom_base.theta(), 0.0, 1e-12);
    EXPECT_LT(o.T_odom_base.x(), 1.0);
  }
  EXPECT_NEAR(std::get<est::OdometryRecord>(c.log.records[4]).T_odom_base.x(), 0.3, 1e-9);
  EXPECT_NEAR(std::get<est::OdometryRecord>(c.log.records[4]).v_mps, 0.2 / 0.1, 1e-6);
}

TEST(LogFormats, LegTrackerScansBecomeScansWithoutOdometry) {
  const std::string path = bcm::testing::WriteTempFile(
      "legs.txt", LegLine(10.0) + "\n" + LegLine(10.1) + "\n" + LegLine(10.2) + "\n");
  const ConvertedLog c = ReadRecordedLog(path);
  EXPECT_EQ(c.format, LogFormat::kLegTrackerScans);
  EXPECT_FALSE(c.has_odometry);
  EXPECT_EQ(c.SensorsReport(), "laser; no odometry, no camera");
  ASSERT_EQ(c.log.records.size(), 3u);
  ASSERT_TRUE(c.log.header.laser);
  EXPECT_EQ(c.log.header.laser->num_beams, 4);
  EXPECT_DOUBLE_EQ(c.log.header.laser->angle_min_rad, -1.0);
  EXPECT_DOUBLE_EQ(c.log.header.laser->range_max_m, 10.0);
  const auto& s = std::get<est::ScanRecord>(c.log.records[2]).scan;
  EXPECT_DOUBLE_EQ(s.t, 10.2);
  EXPECT_FALSE(s.IsReturn(2));  // inf: no return
  EXPECT_FALSE(s.IsReturn(3));  // nan: invalid
  EXPECT_TRUE(s.IsReturn(0));
}

TEST(LogFormats, TheSharedLogsAreToldApart) {
  EXPECT_EQ(DetectLogFormat(bcm::testing::SharedData("slam/radish/seattle-corrected.log.gz")),
            LogFormat::kCarmen);
  EXPECT_EQ(DetectLogFormat(bcm::testing::SharedData("slam/intel/intel_910_flaser_abs_time.log")),
            LogFormat::kCarmen);
  EXPECT_EQ(DetectLogFormat(bcm::testing::SharedData(
                "people/leg_tracker/demo_stationary_simple_environment_scans.txt")),
            LogFormat::kLegTrackerScans);
  EXPECT_EQ(DetectLogFormat(
                bcm::testing::SharedData("people/leg_tracker/positive_1_extracted_scans.txt")),
            LogFormat::kLegTrackerScans);
  EXPECT_THROW(
      (void)DetectLogFormat(bcm::testing::SharedData("people/eth_ucy/ETH/seq_eth/obsmat.txt")),
      ParseError);
}

}  // namespace
}  // namespace bcm::evaluation
