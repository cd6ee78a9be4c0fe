#include "bcm/simulation/body_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::simulation {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using perception::BodyBehavior;
using perception::Coco18;
using perception::HandBehavior;

constexpr double kDeg = M_PI / 180.0;

Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

int Idx(Coco18 k) { return static_cast<int>(k); }

// 0 -> 1 -> 0 over one cycle, smooth at both ends.
double Bump(double u) { return 0.5 * (1.0 - std::cos(2.0 * M_PI * u)); }
double SmoothStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
// Position within a cycle of length period_s, in [0, 1).
double CycleFraction(double t, double period_s) {
  double u = std::fmod(t, period_s) / period_s;
  if (u < 0.0) u += 1.0;
  return u;
}

// Unit direction of a limb hanging from its proximal joint, rotated by
// sagittal flexion (forward positive) after abduction (outward positive,
// side = +1 left, -1 right).
Vector3d LegDirection(double side, double abduction, double flexion) {
  return Rx(side * abduction) * Vector3d(std::sin(flexion), 0.0, -std::cos(flexion));
}

// Arm joint angles: a 4-degree-of-freedom chain (shoulder flexion,
// abduction, humeral rotation; elbow flexion), all in radians.
struct ArmAngles {
  double flexion = 0.0;    // forward raise of the upper arm
  double abduction = 0.0;  // sideways raise, outward positive
  double rotation = 0.0;   // external rotation about the upper arm
  double elbow = 0.0;      // elbow flexion, 0 = straight
};

struct ArmPose {
  Vector3d elbow;  // trunk frame, relative to the shoulder
  Vector3d wrist;
};

// Forward kinematics of one arm in the trunk frame: R_shoulder =
// Rx(side * abduction) Ry(-flexion) Rz(side * rotation); the upper arm
// hangs along -z of R_shoulder, the forearm along -z of R_shoulder
// Ry(-elbow).
ArmPose ArmFk(double side, const ArmAngles& a, double upper_m, double fore_m) {
  const Matrix3d r_shoulder = Rx(side * a.abduction) * Ry(-a.flexion) * Rz(side * a.rotation);
  const Vector3d down(0.0, 0.0, -1.0);
  ArmPose pose;
  pose.elbow = upper_m * (r_shoulder * down);
  pose.wrist = pose.elbow + fore_m * (r_shoulder * Ry(-a.elbow) * down);
  return pose;
}

// Two-link inverse kinematics: the elbow and wrist (relative to the
// shoulder) that bring the wrist as close to `target` as the arm reaches,
// with the elbow bent towards `pole`. The links keep their lengths exactly.
ArmPose ArmIk(const Vector3d& target, const Vector3d& pole, double upper_m, double fore_m) {
  const double reach_max = upper_m + fore_m - 1e-6;
  const double reach_min = std::abs(upper_m - fore_m) + 1e-6;
  double d = target.norm();
  Vector3d u = d > 1e-9 ? Vector3d(target / d) : Vector3d(0.0, 0.0, -1.0);
  d = std::clamp(d, reach_min, reach_max);
  // Elbow on the circle of points at upper_m from the shoulder and fore_m
  // from the wrist, on the pole's side.
  const double a = (upper_m * upper_m - fore_m * fore_m + d * d) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, upper_m * upper_m - a * a));
  Vector3d n = pole - pole.dot(u) * u;
  if (n.norm() < 1e-9) n = u.unitOrthogonal();
  n.normalize();
  ArmPose pose;
  pose.elbow = a * u + h * n;
  pose.wrist = d * u;
  return pose;
}

struct LegPose {
  Vector3d knee;  // pelvis frame, relative to the hip joint
  Vector3d ankle;
};

LegPose LegFk(double side,
              double abduction,
              double hip_flexion,
              double knee_flexion,
              double thigh_m,
              double shank_m) {
  LegPose pose;
  pose.knee = thigh_m * LegDirection(side, abduction, hip_flexion);
  pose.ankle = pose.knee + shank_m * LegDirection(side, abduction, hip_flexion - knee_flexion);
  return pose;
}

void ThrowIfInvalid(const BodyShape& shape, const BodyState& state, const char* where) {
  bcm::ThrowIfInvalid(shape, std::string(where) + ": BodyShape.");
  bcm::ThrowIfInvalid(state, std::string(where) + ": BodyState.");
}

}  // namespace

bool BodyShape::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.InLeftOpenRange("height_m", height_m, 0.5, 2.5, "(0.5, 2.5]");
  check.InLeftOpenRange("ankle_height_ratio", ankle_height_ratio, 0.0, 0.1, "(0, 0.1]");
  check.InLeftOpenRange("shank_ratio", shank_ratio, 0.1, 0.4, "(0.1, 0.4]");
  check.InLeftOpenRange("thigh_ratio", thigh_ratio, 0.1, 0.4, "(0.1, 0.4]");
  check.InLeftOpenRange("trunk_ratio", trunk_ratio, 0.1, 0.45, "(0.1, 0.45]");
  check.InLeftOpenRange("head_ratio", head_ratio, 0.05, 0.2, "(0.05, 0.2]");
  check.InLeftOpenRange("shoulder_width_ratio", shoulder_width_ratio, 0.1, 0.4, "(0.1, 0.4]");
  check.InLeftOpenRange("hip_width_ratio", hip_width_ratio, 0.05, 0.35, "(0.05, 0.35]");
  check.InLeftOpenRange("upper_arm_ratio", upper_arm_ratio, 0.1, 0.3, "(0.1, 0.3]");
  check.InLeftOpenRange("forearm_ratio", forearm_ratio, 0.08, 0.25, "(0.08, 0.25]");
  check.InLeftOpenRange("leg_radius_m", leg_radius_m, 0.0, 0.3, "(0, 0.3]");
  check.InLeftOpenRange("seated_radius_m", seated_radius_m, 0.0, 0.6, "(0, 0.6]");
  check.InRange("gait_scale", gait_scale, 0.5, 1.5, "[0.5, 1.5]");
  // The value prints as std::to_string writes it.
  check.Rule(std::isfinite(phase_offset_s),
             "phase_offset_s",
             std::to_string(phase_offset_s),
             "must be finite");
  const double sum = ankle_height_ratio + shank_ratio + thigh_ratio + trunk_ratio + head_ratio;
  check.Rule(!(sum > 1.0),
             "ankle_height_ratio + shank_ratio + thigh_ratio + trunk_ratio + head_ratio",
             sum,
             "must be <= 1 (the eyes cannot be above the top of the head)");
  return check.ok();
}

bool BodyState::IsValid(std::string* why) const {
  const int b = static_cast<int>(body);
  const int h = static_cast<int>(hand);
  OptionCheck check(why, {"", " = "});
  check.Rule(b >= 0 && b < perception::kNumBodyBehaviors, "body", b, "is not a BodyBehavior");
  check.Rule(h >= 0 && h < perception::kNumHandBehaviors, "hand", h, "is not a HandBehavior");
  // The value prints as std::to_string writes it.
  check.Rule(std::isfinite(phase_s), "phase_s", std::to_string(phase_s), "must be finite");
  check.InRange("speed_mps", speed_mps, 0.0, 3.0, "[0, 3]");
  check.InRange("seat_height_m", seat_height_m, 0.2, 1.0, "[0.2, 1]");
  check.InRange("pick_height_m", pick_height_m, 0.0, 1.2, "[0, 1.2]");
  return check.ok();
}

double GaitCadenceHz(double speed_mps) { return 1.0 + 0.6 * std::max(0.0, speed_mps); }

const std::vector<std::pair<Coco18, Coco18>>& BodyBones() {
  static const std::vector<std::pair<Coco18, Coco18>> kBones = {
      {Coco18::kNeck, Coco18::kRShoulder},      {Coco18::kNeck, Coco18::kLShoulder},
      {Coco18::kRShoulder, Coco18::kLShoulder}, {Coco18::kRShoulder, Coco18::kRElbow},
      {Coco18::kRElbow, Coco18::kRWrist},       {Coco18::kLShoulder, Coco18::kLElbow},
      {Coco18::kLElbow, Coco18::kLWrist},       {Coco18::kRHip, Coco18::kLHip},
      {Coco18::kRHip, Coco18::kRKnee},          {Coco18::kRKnee, Coco18::kRAnkle},
      {Coco18::kLHip, Coco18::kLKnee},          {Coco18::kLKnee, Coco18::kLAnkle},
      {Coco18::kNeck, Coco18::kNose},           {Coco18::kNose, Coco18::kREye},
      {Coco18::kNose, Coco18::kLEye},           {Coco18::kREye, Coco18::kREar},
      {Coco18::kLEye, Coco18::kLEar},           {Coco18::kREar, Coco18::kLEar},
      {Coco18::kNeck, Coco18::kREar},           {Coco18::kNeck, Coco18::kLEar},
  };
  return kBones;
}

Joints3D PoseBody(const BodyShape& shape, const BodyState& state) {
  ThrowIfInvalid(shape, state, "PoseBody");
  const double t = state.phase_s + shape.phase_offset_s;
  const double H = shape.height_m;
  const double thigh = shape.ThighLength();
  const double shank = shape.ShankLength();
  const double leg = thigh + shank;
  const double upper = shape.UpperArmLength();
  const double fore = shape.ForearmLength();
  const double half_shoulder = 0.5 * shape.shoulder_width_ratio * H;
  const double half_hip = 0.5 * shape.hip_width_ratio * H;
  const double head = shape.head_ratio * H;

  const bool sitting = state.body == BodyBehavior::kSit;
  const bool picking = state.body == BodyBehavior::kPickUp;
  const bool walking = state.walking && !sitting && !picking;

  // ---- Pelvis, legs and trunk angles from the body behavior. ----
  double pelvis_yaw = 0.0;
  double trunk_flexion = 0.0, trunk_lateral = 0.0, head_pitch = 0.0, head_yaw = 0.0;
  // Per leg: index 0 right (side -1), 1 left (side +1).
  double hip_flexion[2] = {0.0, 0.0}, knee_flexion[2] = {0.0, 0.0};
  double hip_abduction = 1.5 * kDeg;
  ArmAngles arm[2];         // the default arm pose, overridden by hand behaviors
  double pick_depth = 0.0;  // 0 upright .. 1 lowest point of a pick up

  if (walking) {
    // Gait: stride frequency = cadence / 2; the hips swing so that the
    // step length matches speed / cadence (step = 2 L sin(amplitude)).
    const double cadence_hz = GaitCadenceHz(state.speed_mps);
    const double step_m = state.speed_mps / cadence_hz;
    const double amplitude = shape.gait_scale * std::asin(std::min(0.9, step_m / (2.0 * leg)));
    const double swing_scale = std::min(1.0, state.speed_mps / 1.0);
    const double phi = 2.0 * M_PI * 0.5 * cadence_hz * t;
    for (int i = 0; i < 2; ++i) {
      const double p = phi + (i == 0 ? 0.0 : M_PI);
      hip_flexion[i] = 3.0 * kDeg + amplitude * std::sin(p);
      // The knee flexes during swing (hip moving forward, cos p > 0), most
      // (~60 degrees) a little after the thigh passes the vertical.
      knee_flexion[i] = 5.0 * kDeg + swing_scale * shape.gait_scale * 55.0 * kDeg *
                                         std::pow(std::max(0.0, std::cos(p - M_PI / 6.0)), 2.0);
      // Arms swing opposite to the leg of the same side.
      arm[i].flexion = -0.8 * amplitude * std::sin(p);
      arm[i].abduction = 6.0 * kDeg;
      arm[i].elbow = (15.0 + 10.0 * swing_scale * (1.0 + std::sin(-p)) * 0.5) * kDeg;
    }
    // The pelvis turns a little with the stepping leg (transverse rotation).
    pelvis_yaw = 0.15 * amplitude * std::sin(phi);
    trunk_flexion = 3.0 * kDeg * swing_scale;
  } else if (sitting) {
    trunk_flexion = -5.0 * kDeg;  // leaning back a little
    head_pitch = 5.0 * kDeg * std::sin(2.0 * M_PI * 0.07 * t);
    head_yaw = 15.0 * kDeg * std::sin(2.0 * M_PI * 0.05 * t);
    // Knees at 90 degrees and the ankles on the floor: solve the hip
    // flexion h from thigh cos h + shank sin h = seat - ankle height.
    hip_abduction = 4.0 * kDeg;  // knees a little apart
    // (The abduction tilts the legs' plane: its vertical reach is cos(abd).)
    const double drop = (state.seat_height_m - shape.AnkleHeight()) / std::cos(hip_abduction);
    const double r = std::hypot(thigh, shank);
    const double phi = std::atan2(thigh, shank);
    const double h = drop < r ? M_PI - std::asin(drop / r) - phi : 0.5 * M_PI;  // else dangling
    for (int i = 0; i < 2; ++i) {
      hip_flexion[i] = h;
      knee_flexion[i] = 0.5 * M_PI;
      arm[i].flexion = 25.0 * kDeg;
      arm[i].abduction = 8.0 * kDeg;
      arm[i].elbow = 55.0 * kDeg;
    }
  } else {
    // Standing (also the legs of a pick up, bent below): a small postural
    // sway and the head looking around.
    trunk_lateral = 1.0 * kDeg * std::sin(2.0 * M_PI * 0.23 * t);
    trunk_flexion = 0.8 * kDeg * std::sin(2.0 * M_PI * 0.17 * t + 1.0);
    head_yaw = 12.0 * kDeg * std::sin(2.0 * M_PI * 0.08 * t);
    for (int i = 0; i < 2; ++i) {
      hip_flexion[i] = 0.0;
      knee_flexion[i] = 2.0 * kDeg;
      arm[i].flexion = 3.0 * kDeg + 2.0 * kDeg * std::sin(2.0 * M_PI * 0.2 * t + i);
      arm[i].abduction = 6.0 * kDeg;
      arm[i].elbow = 12.0 * kDeg;
    }
    if (picking) {
      // Bend down and up once per kPickUpCycleS: trunk flexion and a squat
      // (hip flexion = knee flexion / 2 keeps the feet under the pelvis),
      // deeper for lower surfaces.
      pick_depth = Bump(CycleFraction(t, kPickUpCycleS));
      const double low = std::clamp((0.95 - state.pick_height_m) / 0.95, 0.0, 1.0);
      const double trunk_max = (35.0 + 50.0 * low) * kDeg;
      const double knee_max = (20.0 + 100.0 * low) * kDeg;
      trunk_flexion = pick_depth * trunk_max;
      head_pitch = 0.3 * trunk_flexion;
      for (int i = 0; i < 2; ++i) {
        knee_flexion[i] = 2.0 * kDeg + pick_depth * knee_max;
        hip_flexion[i] = 0.5 * knee_flexion[i];
      }
    }
  }

  // ---- Legs (pelvis frame) and the pelvis height. ----
  const Matrix3d r_pelvis = Rz(pelvis_yaw);
  LegPose legs[2];
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1.0 : 1.0;
    legs[i] = LegFk(side, hip_abduction, hip_flexion[i], knee_flexion[i], thigh, shank);
  }
  double pelvis_z;
  if (sitting) {
    pelvis_z = state.seat_height_m;
  } else {
    // The lower ankle rests at ankle height (the stance foot on the floor).
    const double lowest = std::min((r_pelvis * legs[0].ankle).z(), (r_pelvis * legs[1].ankle).z());
    pelvis_z = shape.AnkleHeight() - lowest;
  }
  const Vector3d pelvis(0.0, 0.0, pelvis_z);

  Joints3D j;
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1.0 : 1.0;
    const Vector3d hip = pelvis + r_pelvis * Vector3d(0.0, side * half_hip, 0.0);
    j[Idx(i == 0 ? Coco18::kRHip : Coco18::kLHip)] = hip;
    j[Idx(i == 0 ? Coco18::kRKnee : Coco18::kLKnee)] = hip + r_pelvis * legs[i].knee;
    j[Idx(i == 0 ? Coco18::kRAnkle : Coco18::kLAnkle)] = hip + r_pelvis * legs[i].ankle;
  }

  // ---- Spine, neck and head. ----
  const Matrix3d r_trunk = r_pelvis * Ry(trunk_flexion) * Rx(trunk_lateral);
  const Vector3d neck = pelvis + r_trunk * Vector3d(0.0, 0.0, shape.TrunkLength());
  j[Idx(Coco18::kNeck)] = neck;
  const Matrix3d r_head = r_trunk * Ry(head_pitch) * Rz(head_yaw);
  // Face points relative to the neck joint, as fractions of the
  // shoulder-to-eye height `head`.
  const auto face = [&](double x, double y, double z) {
    return Vector3d(neck + r_head * (head * Vector3d(x, y, z)));
  };
  j[Idx(Coco18::kNose)] = face(0.51, 0.0, 0.80);
  j[Idx(Coco18::kREye)] = face(0.41, -0.16, 1.0);
  j[Idx(Coco18::kLEye)] = face(0.41, 0.16, 1.0);
  j[Idx(Coco18::kREar)] = face(0.0, -0.36, 0.95);
  j[Idx(Coco18::kLEar)] = face(0.0, 0.36, 0.95);

  // ---- Arms: default angles, then the hand behavior overlaid. ----
  // Targets are in the trunk frame relative to the neck; `shoulder[i]` too.
  const Vector3d shoulder[2] = {Vector3d(0.0, -half_shoulder, 0.0),
                                Vector3d(0.0, half_shoulder, 0.0)};
  ArmPose arms[2];
  for (int i = 0; i < 2; ++i) arms[i] = ArmFk(i == 0 ? -1.0 : 1.0, arm[i], upper, fore);
  const Matrix3d r_trunk_inv = r_trunk.transpose();
  const auto to_trunk = [&](const Vector3d& p_person) {
    return Vector3d(r_trunk_inv * (p_person - neck));
  };
  const auto ik = [&](int i, const Vector3d& target_trunk, const Vector3d& pole) {
    arms[i] = ArmIk(target_trunk - shoulder[i], pole, upper, fore);
  };
  const Vector3d ear_r = to_trunk(j[Idx(Coco18::kREar)]);
  const Vector3d nose = to_trunk(j[Idx(Coco18::kNose)]);
  bool right_busy = true;
  switch (state.hand) {
    case HandBehavior::kNone:
      right_busy = false;
      break;
    case HandBehavior::kWave: {
      // Upper arm raised sideways, forearm up, swinging side to side.
      ArmAngles a;
      a.abduction = 95.0 * kDeg;
      a.flexion = 10.0 * kDeg;
      a.rotation = 90.0 * kDeg;
      a.elbow = (90.0 + 30.0 * std::sin(2.0 * M_PI * kWaveFrequencyHz * t)) * kDeg;
      arms[0] = ArmFk(-1.0, a, upper, fore);
      break;
    }
    case HandBehavior::kPunch: {
      // Fast extension (0.15 s), a short hold, retraction to the guard.
      const double u = CycleFraction(t, kPunchCycleS) * kPunchCycleS;
      double e = 0.0;
      if (u < 0.15)
        e = SmoothStep(u / 0.15);
      else if (u < 0.25)
        e = 1.0;
      else if (u < 0.6)
        e = 1.0 - SmoothStep((u - 0.25) / 0.35);
      const Vector3d guard(0.22, -0.6 * half_shoulder, -0.02 * H);
      const Vector3d strike(0.99 * (upper + fore), -0.8 * half_shoulder, 0.0);
      ik(0, (1.0 - e) * guard + e * strike, Vector3d(0.0, -1.0, -1.0));
      break;
    }
    case HandBehavior::kThrow: {
      // Keyframes of the wrist: rest, wind-up behind the head, release in
      // front above the shoulder, follow-through across the body, rest.
      const double u = CycleFraction(t, kThrowCycleS);
      const Vector3d rest(0.05, -half_shoulder - 0.04, -0.95 * (upper + fore));
      const Vector3d keys[] = {rest,
                               Vector3d(-0.25, -half_shoulder - 0.05, 0.30),
                               Vector3d(0.40, -half_shoulder + 0.05, 0.30),
                               Vector3d(0.35, -0.05, -0.35),
                               rest};
      const double times[] = {0.0, 0.35, 0.5, 0.65, 1.0};
      int k = 0;
      while (k < 3 && u >= times[k + 1]) ++k;
      const double s = SmoothStep((u - times[k]) / (times[k + 1] - times[k]));
      ik(0, (1.0 - s) * keys[k] + s * keys[k + 1], Vector3d(-0.3, -1.0, -0.3));
      break;
    }
    case HandBehavior::kPhone: {
      // Wrist below and in front of the right ear, a slight movement.
      const Vector3d target =
          ear_r + Vector3d(0.03, -0.03, -0.08 + 0.01 * std::sin(2.0 * M_PI * 0.3 * t));
      ik(0, target, Vector3d(0.0, -1.0, -1.0));
      break;
    }
    case HandBehavior::kEat: {
      // From in front of the belly to the mouth and back, once per cycle.
      const double e = Bump(CycleFraction(t, kEatCycleS));
      const Vector3d rest(0.30, -0.5 * half_shoulder, -0.38 * shape.TrunkLength() / 0.49);
      const Vector3d mouth = nose + Vector3d(0.05, 0.0, -0.05);
      ik(0, (1.0 - e) * rest + e * mouth, Vector3d(0.2, -1.0, -1.0));
      break;
    }
    case HandBehavior::kClap: {
      // Both wrists meet in front of the chest kClapFrequencyHz times a
      // second (apart by 2 x 1.5 cm at contact: the palms are between).
      const double open = Bump(CycleFraction(t, 1.0 / kClapFrequencyHz));
      const double half_gap = 0.015 + 0.14 * open;
      ik(0, Vector3d(0.32, -half_gap, -0.18), Vector3d(0.0, -1.0, -1.0));
      ik(1, Vector3d(0.32, half_gap, -0.18), Vector3d(0.0, 1.0, -1.0));
      break;
    }
  }

  if (picking) {
    // A hand reaches down to the surface at the low point: the right one,
    // or the left when the right is busy (clapping uses both: no reach).
    const int i = !right_busy ? 0 : (state.hand == HandBehavior::kClap ? -1 : 1);
    if (i >= 0) {
      const double side = i == 0 ? -1.0 : 1.0;
      const Vector3d reach_person(0.45, side * 0.15, state.pick_height_m);
      const Vector3d hang = shoulder[i] + arms[i].wrist;
      const Vector3d target = (1.0 - pick_depth) * hang + pick_depth * to_trunk(reach_person);
      ik(i, target, Vector3d(-0.5, side * 1.0, 0.0));
    }
  }

  for (int i = 0; i < 2; ++i) {
    const Vector3d s = neck + r_trunk * shoulder[i];
    j[Idx(i == 0 ? Coco18::kRShoulder : Coco18::kLShoulder)] = s;
    j[Idx(i == 0 ? Coco18::kRElbow : Coco18::kLElbow)] = s + r_trunk * arms[i].elbow;
    j[Idx(i == 0 ? Coco18::kRWrist : Coco18::kLWrist)] = s + r_trunk * arms[i].wrist;
  }
  return j;
}

std::vector<Circle> LegCircles(const BodyShape& shape,
                               const BodyState& state,
                               const estimation::Pose2& T_map_person,
                               int id,
                               double scan_height_m) {
  ThrowIfInvalid(shape, state, "LegCircles");
  if (!T_map_person.IsFinite()) throw InputError("LegCircles: T_map_person must be finite");
  if (id < 0) throw InputError("LegCircles: id " + std::to_string(id) + " must be >= 0");
  if (!std::isfinite(scan_height_m) || scan_height_m <= 0.0 || scan_height_m > 2.0) {
    std::ostringstream s;
    s << "LegCircles: scan_height_m = " << scan_height_m << " must be in (0, 2]";
    throw InputError(s.str());
  }
  const Joints3D j = PoseBody(shape, state);
  std::vector<Circle> circles;
  if (state.body == BodyBehavior::kSit) {
    // The seated person's lower legs and the seat front in one blob, centred
    // half a thigh in front of the pelvis.
    const Eigen::Vector2d p_person(0.5 * shape.ThighLength(), 0.0);
    circles.push_back(Circle{T_map_person * p_person, shape.seated_radius_m, id});
    return circles;
  }
  // Where each leg (hip -> knee -> ankle) crosses the scan plane; if it
  // does not (scan plane below the ankle or above the hip), its nearest joint.
  const Coco18 chains[2][3] = {{Coco18::kRHip, Coco18::kRKnee, Coco18::kRAnkle},
                               {Coco18::kLHip, Coco18::kLKnee, Coco18::kLAnkle}};
  for (const auto& chain : chains) {
    Vector3d best = j[Idx(chain[2])];
    double best_dz = std::abs(best.z() - scan_height_m);
    bool crossed = false;
    for (int b = 1; b >= 0 && !crossed; --b) {  // shank first, then thigh
      const Vector3d& p = j[Idx(chain[b])];
      const Vector3d& q = j[Idx(chain[b + 1])];
      const double lo = std::min(p.z(), q.z()), hi = std::max(p.z(), q.z());
      if (scan_height_m >= lo && scan_height_m <= hi && hi - lo > 1e-9) {
        const double u = (scan_height_m - q.z()) / (p.z() - q.z());
        best = q + u * (p - q);
        crossed = true;
      } else {
        for (const Vector3d* c : {&p, &q}) {
          if (std::abs(c->z() - scan_height_m) < best_dz) {
            best_dz = std::abs(c->z() - scan_height_m);
            best = *c;
          }
        }
      }
    }
    circles.push_back(
        Circle{T_map_person * Eigen::Vector2d(best.x(), best.y()), shape.leg_radius_m, id});
  }
  return circles;
}

}  // namespace bcm::simulation
