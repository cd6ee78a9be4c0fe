#include "bcm/evaluation/mot/track_csv.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The ParseError of reading `content`, checked for line and field.
void ExpectParseError(const std::string& content,
                      std::size_t line,
                      const std::string& field,
                      const std::string& part) {
  const std::string path = bcm::testing::WriteTempFile("bad.csv", content);
  try {
    ReadTrackCsv(path);
    ADD_FAILURE() << "no throw for:\n" << content;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(TrackCsv, ReadsTheSimulatorGroundTruthFormat) {
  // As WriteObservationsCsv writes it.
  const std::string path = bcm::testing::WriteTempFile(
      "people_gt.csv", "t,id,x,y\n0.1,3,1.5,-2.25\n0.1,7,0,4\n0.2,3,1.55,-2.2\n");
  const TrackCsv csv = ReadTrackCsv(path);
  EXPECT_EQ(csv.columns, (std::vector<std::string>{"t", "id", "x", "y"}));
  ASSERT_EQ(csv.points.size(), 3u);
  EXPECT_DOUBLE_EQ(csv.points[0].t, 0.1);
  EXPECT_EQ(csv.points[1].id, 7);
  EXPECT_DOUBLE_EQ(csv.points[0].p.x(), 1.5);
  EXPECT_DOUBLE_EQ(csv.points[0].p.y(), -2.25);
  EXPECT_EQ(csv.lines, (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_TRUE(csv.extra[2].empty());
  EXPECT_FALSE(csv.HasStateColumns());
  EXPECT_THROW(csv.States(), ParseError);
}

TEST(TrackCsv, KeepsFurtherColumnsAsText) {
  const std::string path =
      bcm::testing::WriteTempFile("tracks.csv", "t,id,x,y,note,score\n1,2,3,4,coasting,0.5\n");
  const TrackCsv csv = ReadTrackCsv(path);
  ASSERT_EQ(csv.points.size(), 1u);
  EXPECT_EQ(csv.columns.size(), 6u);
  EXPECT_EQ(csv.extra[0], (std::vector<std::string>{"coasting", "0.5"}));
}

TEST(TrackCsv, HeaderOnlyGivesNoPoints) {
  const std::string path = bcm::testing::WriteTempFile("empty_tracks.csv", "t,id,x,y\n");
  EXPECT_TRUE(ReadTrackCsv(path).points.empty());
}

TEST(TrackCsv, FullStateRoundTrip) {
  estimation::TrackState a;
  a.t = 12.345678;
  a.id = 4;
  a.p_map = {1.25, -3.5};
  a.v_map = {0.4, -0.1};
  a.covariance_map << 0.04, 0.01, 0.01, 0.09;
  a.body_probabilities = {0.7, 0.2, 0.1};
  estimation::TrackState b = a;
  b.id = -2;
  b.t = 12.445678;
  b.body_probabilities = {0.0, 0.0, 1.0};
  const std::string path = bcm::testing::TempDir() + "/tracks_full.csv";
  WriteTracksCsv(path, {a, b});
  const std::string text = ReadAll(path);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t,id,x,y,vx,vy,cov_xx,cov_xy,cov_yy,p_stand,p_sit,p_pickup");
  EXPECT_NE(text.find("\n12.345678,4,1.25,-3.5,0.4,-0.1,0.04,0.01,0.09,0.7,0.2,0.1\n"),
            std::string::npos)
      << text;
  const TrackCsv csv = ReadTrackCsv(path);
  ASSERT_TRUE(csv.HasStateColumns());
  const std::vector<estimation::TrackState> s = csv.States();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[0].t, a.t, 1e-9);
  EXPECT_EQ(s[1].id, -2);
  EXPECT_TRUE(s[0].p_map.isApprox(a.p_map, 1e-12));
  EXPECT_TRUE(s[0].v_map.isApprox(a.v_map, 1e-12));
  EXPECT_TRUE(s[0].covariance_map.isApprox(a.covariance_map, 1e-12));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s[1].body_probabilities[k], b.body_probabilities[k], 1e-12);
  }
}

TEST(TrackCsv, StateColumnsMayComeInAnyOrderAfterTheFirstFour) {
  const std::string path = bcm::testing::WriteTempFile(
      "reordered.csv",
      "t,id,x,y,p_pickup,p_sit,p_stand,cov_yy,cov_xy,cov_xx,vy,vx,extra\n"
      "0,1,2,3,0.1,0.3,0.6,0.5,0,0.25,-1,1,z\n");
  const std::vector<estimation::TrackState> s = ReadTrackCsv(path).States();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].v_map.x(), 1.0);
  EXPECT_DOUBLE_EQ(s[0].v_map.y(), -1.0);
  EXPECT_DOUBLE_EQ(s[0].covariance_map(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(s[0].covariance_map(1, 1), 0.5);
  EXPECT_DOUBLE_EQ(s[0].body_probabilities[0], 0.6);
  EXPECT_DOUBLE_EQ(s[0].body_probabilities[2], 0.1);
}

TEST(TrackCsv, BadFilesNameLineColumnValueAndRule) {
  ExpectParseError("", 0, "", "empty");
  ExpectParseError("time,id,x,y\n", 1, "t", "must start t,id,x,y");
  ExpectParseError("t,id,y,x\n", 1, "x", "must be 'x'");
  ExpectParseError("t,id,x\n", 1, "y", "must start t,id,x,y");
  ExpectParseError("t,id,x,y,vx,vx\n", 1, "vx", "appears twice");
  ExpectParseError("t,id,x,y,,vx\n", 1, "", "has no name");
  ExpectParseError("t,id,x,y\n0,1,2,3\n0,1,2\n", 3, "", "3 cells but the header has 4");
  ExpectParseError("t,id,x,y\n0,1,2,abc\n", 2, "y", "abc");
  ExpectParseError("t,id,x,y\n0,1,nan,3\n", 2, "x", "nan");
  ExpectParseError("t,id,x,y\n0,1.5,2,3\n", 2, "id", "1.5");
  ExpectParseError("t,id,x,y\n0,99999999999,2,3\n", 2, "id", "int range");
  ExpectParseError("t,id,x,y\n0,1,2,3\n\n0,1,2,3\n", 3, "", "blank line");
  EXPECT_THROW(ReadTrackCsv(bcm::testing::TempDir() + "/missing.csv"), InputError);
}

TEST(TrackCsv, BadStatesNameLineColumnValueAndRule) {
  const std::string header = "t,id,x,y,vx,vy,cov_xx,cov_xy,cov_yy,p_stand,p_sit,p_pickup\n";
  auto expect = [&](const std::string& row, const std::string& field, const std::string& part) {
    const std::string path = bcm::testing::WriteTempFile("bad_state.csv", header + row);
    const TrackCsv csv = ReadTrackCsv(path);
    try {
      csv.States();
      ADD_FAILURE() << "no throw for " << row;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 2u) << e.what();
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect("0,1,0,0,x,0,1,0,1,1,0,0\n", "vx", "x");
  expect("0,1,0,0,0,0,-1,0,1,1,0,0\n", "cov_xx", "'-1' is negative");
  expect("0,1,0,0,0,0,1,0,-0.5,1,0,0\n", "cov_yy", "'-0.5' is negative");
  expect("0,1,0,0,0,0,1,2,1,1,0,0\n", "cov_xy", "indefinite");
  expect("0,1,0,0,0,0,1,0,1,1.5,-0.5,0\n", "p_stand", "[0, 1]");
  expect("0,1,0,0,0,0,1,0,1,0.5,0.4,0\n", "p_pickup", "sum to 1");
}

TEST(TrackCsv, WriterRefusesNonFiniteValuesBeforeWriting) {
  estimation::TrackState s;
  s.v_map.x() = std::nan("");
  const std::string path = bcm::testing::TempDir() + "/never.csv";
  EXPECT_THROW(WriteTracksCsv(path, {estimation::TrackState{}, s}), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(WriteMotChallengeCsv(path, {{std::nan(""), 1, {0, 0}}}), InputError);
  EXPECT_THROW(WriteMotChallengeCsv(path, {}, -1.0), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(TrackCsv, MotChallengeFramesAreOneBasedIndicesOfTheDistinctTimes) {
  const std::string path = bcm::testing::TempDir() + "/tracks_mot.txt";
  // Times 5.0, 5.0004 (the same frame within 1 ms) and 5.1; written sorted
  // by frame, then id.
  WriteMotChallengeCsv(
      path,
      {{5.1, 2, {1.0, 2.0}}, {5.0, 9, {0.5, -0.5}}, {5.0004, 2, {1.0, 1.9}}, {5.1, 1, {3.0, 3.0}}});
  EXPECT_EQ(ReadAll(path),
            "1,2,-1,-1,-1,-1,1,1,1.9,0\n"
            "1,9,-1,-1,-1,-1,1,0.5,-0.5,0\n"
            "2,1,-1,-1,-1,-1,1,3,3,0\n"
            "2,2,-1,-1,-1,-1,1,1,2,0\n");
}

}  // namespace
}  // namespace bcm::evaluation
