#include "bcm/simulation/body_model.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::simulation {
namespace {

using Eigen::Vector3d;
using perception::BodyBehavior;
using perception::Coco18;
using perception::HandBehavior;

const Vector3d& J(const Joints3D& j, Coco18 k) { return j[static_cast<int>(k)]; }
Vector3d MidHip(const Joints3D& j) { return 0.5 * (J(j, Coco18::kRHip) + J(j, Coco18::kLHip)); }

BodyState State(BodyBehavior body,
                HandBehavior hand,
                double phase_s,
                bool walking = false,
                double speed_mps = 0.0) {
  BodyState s;
  s.body = body;
  s.hand = hand;
  s.phase_s = phase_s;
  s.walking = walking;
  s.speed_mps = speed_mps;
  return s;
}

// The minimum (or maximum) of f over phases [0, period] in 10 ms steps.
double MinOver(double period_s, const std::function<double(double)>& f) {
  double m = std::numeric_limits<double>::infinity();
  for (double t = 0.0; t <= period_s; t += 0.01) m = std::min(m, f(t));
  return m;
}
double MaxOver(double period_s, const std::function<double(double)>& f) {
  return -MinOver(period_s, [&](double t) { return -f(t); });
}

TEST(BodyShape, DefaultsValidAndEachBadFieldRejected) {
  std::string why;
  EXPECT_TRUE(BodyShape().IsValid(&why)) << why;
  EXPECT_TRUE(BodyState().IsValid(&why)) << why;
  struct Bad {
    std::function<void(BodyShape&)> set;
    std::string field;
  };
  const std::vector<Bad> bad = {
      {[](BodyShape& s) { s.height_m = 0.3; }, "height_m"},
      {[](BodyShape& s) { s.height_m = std::nan(""); }, "height_m"},
      {[](BodyShape& s) { s.shank_ratio = 0.0; }, "shank_ratio"},
      {[](BodyShape& s) { s.thigh_ratio = 0.5; }, "thigh_ratio"},
      {[](BodyShape& s) { s.upper_arm_ratio = -0.1; }, "upper_arm_ratio"},
      {[](BodyShape& s) { s.forearm_ratio = 0.3; }, "forearm_ratio"},
      {[](BodyShape& s) { s.leg_radius_m = 0.0; }, "leg_radius_m"},
      {[](BodyShape& s) { s.seated_radius_m = 1.0; }, "seated_radius_m"},
      {[](BodyShape& s) { s.gait_scale = 2.0; }, "gait_scale"},
      {[](BodyShape& s) { s.phase_offset_s = INFINITY; }, "phase_offset_s"},
      {[](BodyShape& s) {
         s.trunk_ratio = 0.45;
         s.head_ratio = 0.2;
       },
       "head_ratio = "},  // the sum rule names the ratios
  };
  for (const Bad& b : bad) {
    BodyShape s;
    b.set(s);
    why.clear();
    EXPECT_FALSE(s.IsValid(&why)) << b.field;
    EXPECT_NE(why.find(b.field), std::string::npos) << why;
  }
}

TEST(BodyState, BadStateThrowsNamingTheField) {
  BodyState s;
  s.speed_mps = -0.5;
  try {
    PoseBody(BodyShape(), s);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("BodyState.speed_mps = -0.5"), std::string::npos)
        << e.what();
  }
  s = BodyState();
  s.phase_s = std::nan("");
  EXPECT_THROW(PoseBody(BodyShape(), s), InputError);
  s = BodyState();
  s.seat_height_m = 0.1;
  EXPECT_THROW(PoseBody(BodyShape(), s), InputError);
  s = BodyState();
  s.hand = static_cast<HandBehavior>(42);
  EXPECT_THROW(PoseBody(BodyShape(), s), InputError);
  BodyShape shape;
  shape.height_m = 3.0;
  EXPECT_THROW(PoseBody(shape, BodyState()), InputError);
}

TEST(PoseBody, StandingJointHeightsOrdered) {
  const BodyShape shape;
  for (double t : {0.0, 1.3, 7.7}) {
    const Joints3D j = PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kNone, t));
    for (Coco18 head :
         {Coco18::kNose, Coco18::kREye, Coco18::kLEye, Coco18::kREar, Coco18::kLEar}) {
      EXPECT_GT(J(j, head).z(), J(j, Coco18::kNeck).z());
      EXPECT_LT(J(j, head).z(), shape.height_m);
    }
    EXPECT_GT(J(j, Coco18::kNeck).z(), J(j, Coco18::kRHip).z());
    for (auto [hip, knee, ankle] : {std::tuple{Coco18::kRHip, Coco18::kRKnee, Coco18::kRAnkle},
                                    std::tuple{Coco18::kLHip, Coco18::kLKnee, Coco18::kLAnkle}}) {
      EXPECT_GT(J(j, hip).z(), J(j, knee).z());
      EXPECT_GT(J(j, knee).z(), J(j, ankle).z());
    }
    // Eyes at ~0.936 H, shoulders at ~0.818 H, hips at ~0.53 H (Drillis &
    // Contini), the lower ankle on the floor at ankle height.
    EXPECT_NEAR(J(j, Coco18::kREye).z(), 0.936 * shape.height_m, 0.02);
    EXPECT_NEAR(J(j, Coco18::kNeck).z(), 0.818 * shape.height_m, 0.01);
    EXPECT_NEAR(MidHip(j).z(), 0.530 * shape.height_m, 0.01);
    EXPECT_NEAR(
        std::min(J(j, Coco18::kRAnkle).z(), J(j, Coco18::kLAnkle).z()), shape.AnkleHeight(), 1e-9);
    // Origin under the pelvis; the person's left is +y.
    EXPECT_NEAR(MidHip(j).x(), 0.0, 1e-12);
    EXPECT_NEAR(MidHip(j).y(), 0.0, 1e-12);
    EXPECT_GT(J(j, Coco18::kLShoulder).y(), 0.1);
    EXPECT_LT(J(j, Coco18::kRShoulder).y(), -0.1);
    EXPECT_GT(J(j, Coco18::kNose).x(), J(j, Coco18::kREar).x());  // face forward
  }
}

TEST(PoseBody, StandingSwaysOnlyALittle) {
  const BodyShape shape;
  const Joints3D a = PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kNone, 0.0));
  const Joints3D b = PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kNone, 2.1));
  const double moved = (J(a, Coco18::kNeck) - J(b, Coco18::kNeck)).norm();
  EXPECT_GT(moved, 1e-4);
  EXPECT_LT(moved, 0.05);
}

TEST(PoseBody, ProportionalToHeight) {
  BodyShape tall;
  tall.height_m = 1.90;
  const Joints3D a = PoseBody(BodyShape(), State(BodyBehavior::kStand, HandBehavior::kNone, 0.7));
  const Joints3D b = PoseBody(tall, State(BodyBehavior::kStand, HandBehavior::kNone, 0.7));
  for (int k = 0; k < perception::kNumCoco18; ++k) {
    EXPECT_LT((b[k] - a[k] * (1.90 / 1.70)).norm(), 1e-9) << k;
  }
}

TEST(PoseBody, SittingPelvisAtSeatHeightFeetOnFloor) {
  const BodyShape shape;
  for (double seat : {0.40, 0.45, 0.50}) {
    BodyState s = State(BodyBehavior::kSit, HandBehavior::kNone, 3.0);
    s.seat_height_m = seat;
    const Joints3D j = PoseBody(shape, s);
    EXPECT_NEAR(MidHip(j).z(), seat, 1e-12);
    for (auto [hip, knee, ankle] : {std::tuple{Coco18::kRHip, Coco18::kRKnee, Coco18::kRAnkle},
                                    std::tuple{Coco18::kLHip, Coco18::kLKnee, Coco18::kLAnkle}}) {
      EXPECT_NEAR(J(j, ankle).z(), shape.AnkleHeight(), 1e-9);
      // Thigh about horizontal and forward, knee at 90 degrees.
      const Vector3d thigh = J(j, knee) - J(j, hip), shank = J(j, ankle) - J(j, knee);
      EXPECT_GT(thigh.x(), 0.9 * thigh.norm());
      EXPECT_NEAR(thigh.dot(shank), 0.0, 1e-9);
    }
    EXPECT_GT(J(j, Coco18::kNeck).z(), seat + 0.4);  // upright trunk
  }
}

TEST(PoseBody, PickUpLowersTheWristAndComesBackUp) {
  const BodyShape shape;
  const auto wrist_z = [&](double t, double surface_m) {
    BodyState s = State(BodyBehavior::kPickUp, HandBehavior::kNone, t);
    s.pick_height_m = surface_m;
    return J(PoseBody(shape, s), Coco18::kRWrist).z();
  };
  // Table height: at the low point (half a cycle) the wrist is at the table.
  const double low = wrist_z(0.5 * kPickUpCycleS, 0.75);
  EXPECT_LT(low, 0.8);
  EXPECT_NEAR(low, 0.75, 0.02);
  EXPECT_NEAR(MinOver(kPickUpCycleS, [&](double t) { return wrist_z(t, 0.75); }), low, 0.01);
  EXPECT_GT(wrist_z(0.0, 0.75), low + 0.05);  // starts upright
  // The cycle repeats (up to the slow postural sway of the arms).
  EXPECT_NEAR(wrist_z(kPickUpCycleS, 0.75), wrist_z(0.0, 0.75), 0.01);
  // From the floor: a deep bend.
  EXPECT_LT(wrist_z(0.5 * kPickUpCycleS, 0.0), 0.15);
  // The trunk flexes: the neck moves forward and down.
  const Joints3D j =
      PoseBody(shape, State(BodyBehavior::kPickUp, HandBehavior::kNone, 0.5 * kPickUpCycleS));
  EXPECT_GT(J(j, Coco18::kNeck).x(), 0.25);
  EXPECT_LT(J(j, Coco18::kNeck).z(), 0.818 * shape.height_m - 0.2);
}

TEST(PoseBody, WalkingLegsAlternate) {
  const BodyShape shape;
  const double speed = 1.2;
  const double stride_s = 2.0 / GaitCadenceHz(speed);
  const auto pose = [&](double t) {
    return PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kNone, t, true, speed));
  };
  const auto lead = [&](double t) {  // right ankle ahead of the left (m)
    const Joints3D j = pose(t);
    return J(j, Coco18::kRAnkle).x() - J(j, Coco18::kLAnkle).x();
  };
  EXPECT_GT(MaxOver(stride_s, lead), 0.3);
  EXPECT_LT(MinOver(stride_s, lead), -0.3);
  for (double t : {0.1, 0.37, 0.8}) {
    // Half a stride later the legs have swapped roles.
    const Joints3D a = pose(t), b = pose(t + 0.5 * stride_s);
    EXPECT_NEAR(J(a, Coco18::kRAnkle).x(), J(b, Coco18::kLAnkle).x(), 1e-9);
    EXPECT_NEAR(J(a, Coco18::kRAnkle).z(), J(b, Coco18::kLAnkle).z(), 1e-9);
    // Arms swing against the legs: the right wrist is behind when the right leg is ahead.
    if (std::abs(lead(t)) > 0.2) {
      EXPECT_LT((J(a, Coco18::kRWrist).x() - J(a, Coco18::kLWrist).x()) * lead(t), 0.0);
    }
    // A foot stays on the floor.
    EXPECT_NEAR(
        std::min(J(a, Coco18::kRAnkle).z(), J(a, Coco18::kLAnkle).z()), shape.AnkleHeight(), 1e-9);
  }
  // Faster walking: longer steps and a higher cadence.
  const double slow_stride_s = 2.0 / GaitCadenceHz(0.5);
  const double slow = MaxOver(slow_stride_s, [&](double t) {
    const Joints3D j =
        PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kNone, t, true, 0.5));
    return J(j, Coco18::kRAnkle).x() - J(j, Coco18::kLAnkle).x();
  });
  EXPECT_LT(slow, MaxOver(stride_s, lead) - 0.1);
  EXPECT_GT(GaitCadenceHz(1.2), GaitCadenceHz(0.5));
}

TEST(PoseBody, WaveRaisesTheWristAboveTheShoulderAndOscillates) {
  const BodyShape shape;
  double y_min = 1e9, y_max = -1e9;
  for (double t = 0.0; t < 1.0; t += 0.02) {
    const Joints3D j = PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kWave, t));
    EXPECT_GT(J(j, Coco18::kRWrist).z(), J(j, Coco18::kRShoulder).z() + 0.1) << t;
    EXPECT_GT(J(j, Coco18::kRElbow).z(), J(j, Coco18::kRShoulder).z() - 0.1) << t;
    EXPECT_LT(J(j, Coco18::kLWrist).z(), J(j, Coco18::kLShoulder).z()) << t;  // the other arm hangs
    y_min = std::min(y_min, J(j, Coco18::kRWrist).y());
    y_max = std::max(y_max, J(j, Coco18::kRWrist).y());
  }
  EXPECT_GT(y_max - y_min, 0.1);  // side to side
  // ~2 Hz: the pose repeats after half a second.
  const Joints3D a = PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kWave, 0.3));
  const Joints3D b = PoseBody(shape, State(BodyBehavior::kStand, HandBehavior::kWave, 0.8));
  EXPECT_LT((J(a, Coco18::kRWrist) - J(b, Coco18::kRWrist)).norm(), 0.03);
}

TEST(PoseBody, HandBehaviorsPlaceTheHands) {
  const BodyShape shape;
  const auto pose = [&](HandBehavior h, double t) {
    return PoseBody(shape, State(BodyBehavior::kStand, h, t));
  };
  // Phone: the wrist at the right ear.
  for (double t : {0.0, 2.0}) {
    const Joints3D j = pose(HandBehavior::kPhone, t);
    EXPECT_LT((J(j, Coco18::kRWrist) - J(j, Coco18::kREar)).norm(), 0.12);
  }
  // Eat: the wrist comes to the mouth and goes back down, once per cycle.
  const auto wrist_to_nose = [&](double t) {
    const Joints3D j = pose(HandBehavior::kEat, t);
    return (J(j, Coco18::kRWrist) - J(j, Coco18::kNose)).norm();
  };
  EXPECT_LT(MinOver(kEatCycleS, wrist_to_nose), 0.1);
  EXPECT_GT(MaxOver(kEatCycleS, wrist_to_nose), 0.35);
  // Clap: the wrists meet in front of the chest and part again.
  const auto gap = [&](double t) {
    const Joints3D j = pose(HandBehavior::kClap, t);
    return (J(j, Coco18::kRWrist) - J(j, Coco18::kLWrist)).norm();
  };
  EXPECT_LT(MinOver(1.0, gap), 0.04);
  EXPECT_GT(MaxOver(1.0, gap), 0.2);
  const Joints3D clap = pose(HandBehavior::kClap, 0.0);
  EXPECT_GT(J(clap, Coco18::kRWrist).x(), 0.25);
  EXPECT_LT(J(clap, Coco18::kRWrist).z(), J(clap, Coco18::kNeck).z());
  EXPECT_GT(J(clap, Coco18::kRWrist).z(), MidHip(clap).z());
  // Punch: a fast forward extension to nearly the full arm, then back.
  const double arm = shape.UpperArmLength() + shape.ForearmLength();
  const auto reach = [&](double t) {
    const Joints3D j = pose(HandBehavior::kPunch, t);
    return (J(j, Coco18::kRWrist) - J(j, Coco18::kRShoulder)).x();
  };
  EXPECT_GT(reach(0.2), 0.95 * arm);
  EXPECT_LT(reach(0.8), 0.5 * arm);
  // Throw: the wrist goes back above the shoulder, then forward.
  const auto wrist = [&](double t) { return J(pose(HandBehavior::kThrow, t), Coco18::kRWrist); };
  const Vector3d windup = wrist(0.35 * kThrowCycleS);
  const Vector3d shoulder = J(pose(HandBehavior::kThrow, 0.35 * kThrowCycleS), Coco18::kRShoulder);
  EXPECT_LT(windup.x(), shoulder.x() - 0.15);
  EXPECT_GT(windup.z(), shoulder.z() + 0.2);
  EXPECT_GT(wrist(0.5 * kThrowCycleS).x(), shoulder.x() + 0.3);
}

TEST(PoseBody, BoneLengthsConstantAcrossBehaviorsAndPhases) {
  BodyShape shape;
  shape.height_m = 1.63;
  shape.phase_offset_s = 0.37;
  const Joints3D ref = PoseBody(shape, BodyState());
  const auto length = [](const Joints3D& j, Coco18 a, Coco18 b) {
    return (J(j, a) - J(j, b)).norm();
  };
  int checked = 0;
  for (int body = 0; body < perception::kNumBodyBehaviors; ++body) {
    for (int hand = 0; hand < perception::kNumHandBehaviors; ++hand) {
      for (bool walking : {false, true}) {
        for (double t = 0.0; t < 4.0; t += 0.07) {
          BodyState s = State(static_cast<BodyBehavior>(body),
                              static_cast<HandBehavior>(hand),
                              t,
                              walking,
                              walking ? 1.4 : 0.0);
          const Joints3D j = PoseBody(shape, s);
          for (const auto& [a, b] : BodyBones()) {
            ASSERT_NEAR(length(j, a, b), length(ref, a, b), 1e-9)
                << perception::ToString(a) << "-" << perception::ToString(b) << " body " << body
                << " hand " << hand << " walking " << walking << " t " << t;
            ++checked;
          }
          // The spine: pelvis (mid-hip) to neck.
          ASSERT_NEAR((J(j, Coco18::kNeck) - MidHip(j)).norm(), shape.TrunkLength(), 1e-9);
        }
      }
    }
  }
  EXPECT_GT(checked, 10000);
  // The reference lengths are the shape's.
  EXPECT_NEAR(length(ref, Coco18::kRShoulder, Coco18::kRElbow), shape.UpperArmLength(), 1e-12);
  EXPECT_NEAR(length(ref, Coco18::kLElbow, Coco18::kLWrist), shape.ForearmLength(), 1e-12);
  EXPECT_NEAR(length(ref, Coco18::kRHip, Coco18::kRKnee), shape.ThighLength(), 1e-12);
  EXPECT_NEAR(length(ref, Coco18::kLKnee, Coco18::kLAnkle), shape.ShankLength(), 1e-12);
}

TEST(PoseBody, PhaseOffsetShiftsTheMotion) {
  BodyShape shifted;
  shifted.phase_offset_s = 0.4;
  const Joints3D a =
      PoseBody(shifted, State(BodyBehavior::kStand, HandBehavior::kEat, 1.0, true, 1.0));
  const Joints3D b =
      PoseBody(BodyShape(), State(BodyBehavior::kStand, HandBehavior::kEat, 1.4, true, 1.0));
  const Joints3D c =
      PoseBody(BodyShape(), State(BodyBehavior::kStand, HandBehavior::kEat, 1.0, true, 1.0));
  for (int k = 0; k < perception::kNumCoco18; ++k) EXPECT_LT((a[k] - b[k]).norm(), 1e-12);
  EXPECT_GT((J(a, Coco18::kRWrist) - J(c, Coco18::kRWrist)).norm(), 0.01);
}

TEST(LegCircles, StandingLegsUnderTheHipsInTheMapFrame) {
  const BodyShape shape;
  const estimation::Pose2 T_map_person(2.0, 3.0, M_PI / 2);  // facing +y
  const std::vector<Circle> legs = LegCircles(shape, BodyState(), T_map_person, 12);
  ASSERT_EQ(legs.size(), 2u);
  const double half_hip = 0.5 * shape.hip_width_ratio * shape.height_m;
  // Right leg (person -y) is at map +x when facing +y.
  EXPECT_NEAR(legs[0].center.x(), 2.0 + half_hip, 0.03);
  EXPECT_NEAR(legs[1].center.x(), 2.0 - half_hip, 0.03);
  EXPECT_NEAR(legs[0].center.y(), 3.0, 0.03);
  for (const Circle& c : legs) {
    EXPECT_EQ(c.id, 12);
    EXPECT_EQ(c.radius_m, shape.leg_radius_m);
  }
}

TEST(LegCircles, WalkingLegsMoveAndSittingIsOneBlob) {
  const BodyShape shape;
  const estimation::Pose2 T_map_person(1.0, 1.0, 0.0);
  const double stride_s = 2.0 / GaitCadenceHz(1.3);
  double lead_min = 1e9, lead_max = -1e9;
  for (double t = 0.0; t < stride_s; t += 0.02) {
    const auto legs = LegCircles(
        shape, State(BodyBehavior::kStand, HandBehavior::kNone, t, true, 1.3), T_map_person, 3);
    lead_min = std::min(lead_min, legs[0].center.x() - legs[1].center.x());
    lead_max = std::max(lead_max, legs[0].center.x() - legs[1].center.x());
  }
  EXPECT_LT(lead_min, -0.2);
  EXPECT_GT(lead_max, 0.2);
  const auto seated =
      LegCircles(shape, State(BodyBehavior::kSit, HandBehavior::kNone, 1.0), T_map_person, 3);
  ASSERT_EQ(seated.size(), 1u);
  EXPECT_EQ(seated[0].radius_m, shape.seated_radius_m);
  EXPECT_GT(seated[0].center.x(), 1.0);  // in front of the pelvis
}

TEST(LegCircles, BadInputThrows) {
  const BodyShape shape;
  EXPECT_THROW(LegCircles(shape, BodyState(), estimation::Pose2(), -1), InputError);
  EXPECT_THROW(LegCircles(shape, BodyState(), estimation::Pose2(), 1, 0.0), InputError);
  EXPECT_THROW(LegCircles(shape, BodyState(), estimation::Pose2(std::nan(""), 0, 0), 1),
               InputError);
  BodyState s;
  s.speed_mps = 5.0;
  EXPECT_THROW(LegCircles(shape, s, estimation::Pose2(), 1), InputError);
}

}  // namespace
}  // namespace bcm::simulation
