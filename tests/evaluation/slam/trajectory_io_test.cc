#include "bcm/evaluation/slam/trajectory_io.h"

#include <cmath>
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

TEST(TumTrajectory, WritesMicrosecondStampsAndPlanarQuaternionsAndReadsThemBack) {
  const std::string path = bcm::testing::TempDir() + "/traj.tum";
  const std::vector<double> t = {1000000000.123456, 1000000000.2, 1000000001.000001};
  const std::vector<estimation::Pose2> T = {estimation::Pose2(1.0, 2.0, M_PI / 2),
                                            estimation::Pose2(-0.5, 0.25, -3.0),
                                            estimation::Pose2(0.0, 0.0, M_PI)};
  WriteTumTrajectory(path, t, T);
  const std::string text = ReadAll(path);
  EXPECT_NE(text.find("\n1000000000.123456 1 2 0 0 0 0.707106781 0.707106781\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\n1000000000.200000 "), std::string::npos) << text;
  EXPECT_NE(text.find("\n1000000001.000001 0 0 0 0 0 1 "), std::string::npos) << text;
  const TumTrajectory r = ReadTumTrajectory(path);
  ASSERT_EQ(r.t_s.size(), 3u);
  EXPECT_EQ(r.line[0], 2u);  // after the header comment
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.t_s[i], t[i], 1e-6);
    EXPECT_NEAR(r.T_world_base[i].x(), T[i].x(), 1e-8);
    EXPECT_NEAR(r.T_world_base[i].y(), T[i].y(), 1e-8);
    EXPECT_NEAR(
        std::abs(estimation::WrapAngle(r.T_world_base[i].theta() - T[i].theta())), 0.0, 1e-8);
  }
}

TEST(TumTrajectory, WriterRejectsBadInputBeforeTouchingTheFile) {
  const std::string path = bcm::testing::TempDir() + "/bad.tum";
  EXPECT_THROW(WriteTumTrajectory(path, {1.0, 2.0}, {estimation::Pose2()}), InputError);
  EXPECT_THROW(WriteTumTrajectory(path, {1.0}, {estimation::Pose2(std::nan(""), 0, 0)}),
               InputError);
  EXPECT_FALSE(std::ifstream(path).good());
}

void ExpectParseError(const std::string& content,
                      std::size_t line,
                      const std::string& field,
                      const std::string& words) {
  const std::string path = bcm::testing::WriteTempFile("bad_traj.tum", content);
  try {
    ReadTumTrajectory(path);
    FAIL() << "no throw for " << content;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_traj.tum"), std::string::npos) << e.what();
  }
}

TEST(TumTrajectory, ReaderNamesLineAndFieldOfBadContent) {
  const std::string ok = "# c\n1.0 0 0 0 0 0 0 1\n";
  ExpectParseError(ok + "2.0 0 0 0 0 0 1\n", 3, "", "expected 8 tokens");
  ExpectParseError(ok + "2.0 0 nan 0 0 0 0 1\n", 3, "y", "");
  ExpectParseError(ok + "2.0 0 0 0.5 0 0 0 1\n", 3, "z", "out of the plane");
  ExpectParseError(ok + "2.0 0 0 0 0.1 0 0 0.995\n", 3, "qx", "rotation about z");
  ExpectParseError(ok + "2.0 0 0 0 0 0 0 0.9\n", 3, "qw", "norm");
  ExpectParseError("# only a comment\n", 0, "", "no pose");
  EXPECT_THROW(ReadTumTrajectory("/nonexistent/traj.tum"), InputError);
}

TEST(TumTrajectory, TimeGoingBackwardsIsKeptInOrderAndCounted) {
  const std::string path = bcm::testing::TempDir() + "/back.tum";
  WriteTumTrajectory(path,
                     {2.0, 1.5, 3.0},
                     {estimation::Pose2(), estimation::Pose2(1, 0, 0), estimation::Pose2(2, 0, 0)});
  const TumTrajectory r = ReadTumTrajectory(path);
  ASSERT_EQ(r.t_s.size(), 3u);
  EXPECT_EQ(r.time_regressions, 1u);
  EXPECT_EQ(r.t_s[1], 1.5);
  EXPECT_EQ(r.T_world_base[1].x(), 1.0);
}

TEST(AbsoluteTrajectoryError, RecoversARigidMotionExactly) {
  const std::vector<estimation::Pose2> ref = {estimation::Pose2(0, 0, 0),
                                              estimation::Pose2(1, 0, 0.1),
                                              estimation::Pose2(0, 1, -0.2),
                                              estimation::Pose2(2, 3, 1.0)};
  const estimation::Pose2 T_est_ref(5.0, 5.0, M_PI / 2);
  std::vector<estimation::Pose2> est;
  for (const estimation::Pose2& p : ref) est.push_back(T_est_ref * p);
  const AteResult a = AbsoluteTrajectoryError(ref, est);
  EXPECT_EQ(a.n, 4u);
  EXPECT_NEAR(a.rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(a.rot_rmse_deg, 0.0, 1e-9);
  EXPECT_NEAR(a.T_reference_estimate.theta(), -M_PI / 2, 1e-12);
  const estimation::Pose2 inv = T_est_ref.inverse();
  EXPECT_NEAR(a.T_reference_estimate.x(), inv.x(), 1e-12);
  EXPECT_NEAR(a.T_reference_estimate.y(), inv.y(), 1e-12);
}

TEST(AbsoluteTrajectoryError, MatchesAHandComputedCase) {
  // Centred reference (-1, 0), (1, 0); estimate (-1, 0.1), (1, -0.1). The
  // best rotation is atan2(0.2, 2) = 0.0997 rad; it maps the estimate onto
  // (-+sqrt(1.01), 0): each error sqrt(1.01) - 1 = 0.0049876 m.
  const std::vector<estimation::Pose2> ref = {estimation::Pose2(-1, 0, 0),
                                              estimation::Pose2(1, 0, 0)};
  const std::vector<estimation::Pose2> est = {estimation::Pose2(-1, 0.1, 0),
                                              estimation::Pose2(1, -0.1, 0)};
  const AteResult a = AbsoluteTrajectoryError(ref, est);
  EXPECT_NEAR(a.T_reference_estimate.theta(), std::atan2(0.2, 2.0), 1e-12);
  EXPECT_NEAR(a.rmse_m, std::sqrt(1.01) - 1.0, 1e-12);
  EXPECT_NEAR(a.mean_m, std::sqrt(1.01) - 1.0, 1e-12);
  EXPECT_NEAR(a.max_m, std::sqrt(1.01) - 1.0, 1e-12);
  EXPECT_NEAR(a.rot_rmse_deg, std::atan2(0.2, 2.0) * 180.0 / M_PI, 1e-9);
}

TEST(AbsoluteTrajectoryError, RejectsBadInput) {
  EXPECT_THROW(AbsoluteTrajectoryError({estimation::Pose2()}, {estimation::Pose2()}), InputError);
  EXPECT_THROW(
      AbsoluteTrajectoryError({estimation::Pose2(), estimation::Pose2()}, {estimation::Pose2()}),
      InputError);
  EXPECT_THROW(AbsoluteTrajectoryError({estimation::Pose2(), estimation::Pose2(std::nan(""), 0, 0)},
                                       {estimation::Pose2(), estimation::Pose2()}),
               InputError);
}

}  // namespace
}  // namespace bcm::evaluation
