#include "bcm/evaluation/datasets/skeleton3d.h"

#include <cmath>
#include <sstream>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

constexpr std::string_view kKinectJointNames[kNumKinectJoints] = {
    "hip_center", "spine",      "shoulder_center", "head",    "shoulder_l", "elbow_l", "wrist_l",
    "hand_l",     "shoulder_r", "elbow_r",         "wrist_r", "hand_r",     "hip_l",   "knee_l",
    "ankle_l",    "foot_l",     "hip_r",           "knee_r",  "ankle_r",    "foot_r"};

}  // namespace

std::string_view ToString(KinectJoint j) {
  const int i = static_cast<int>(j);
  BCM_CHECK(i >= 0 && i < kNumKinectJoints, "KinectJoint value " << i);
  return kKinectJointNames[i];
}

KinectJoint KinectJointFromString(std::string_view name) {
  for (int i = 0; i < kNumKinectJoints; ++i) {
    if (kKinectJointNames[i] == name) return static_cast<KinectJoint>(i);
  }
  std::string known;
  for (int i = 0; i < kNumKinectJoints; ++i) {
    known += (i ? ", " : "") + std::string(kKinectJointNames[i]);
  }
  throw InputError("unknown Kinect joint '" + std::string(name) + "' (known: " + known + ")");
}

int Skeleton3D::NumValid() const {
  int n = 0;
  for (const Joint3D& j : joints) n += j.valid ? 1 : 0;
  return n;
}

void ValidateSkeleton3DSequence(const Skeleton3DSequence& sequence, const std::string& where) {
  for (std::size_t f = 0; f < sequence.frames.size(); ++f) {
    const Skeleton3D& s = sequence.frames[f];
    if (!std::isfinite(s.t_s)) {
      std::ostringstream out;
      out << where << ": frame " << f << " has a non-finite time " << s.t_s;
      throw InputError(out.str());
    }
    if (f > 0 && !(s.t_s > sequence.frames[f - 1].t_s)) {
      std::ostringstream out;
      out << where << ": frame " << f << " time " << s.t_s << " s is not after frame " << f - 1
          << " time " << sequence.frames[f - 1].t_s << " s (times must strictly increase)";
      throw InputError(out.str());
    }
    for (int j = 0; j < kNumKinectJoints; ++j) {
      const Joint3D& joint = s.joints[j];
      if (joint.valid && !joint.p_kinect.allFinite()) {
        std::ostringstream out;
        out << where << ": frame " << f << " joint " << kKinectJointNames[j]
            << " is valid but not finite (" << joint.p_kinect.transpose() << ")";
        throw InputError(out.str());
      }
    }
  }
}

bool ResampleOptions::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "})
      .Positive("rate_hz", rate_hz)
      .Positive("max_gap_s", max_gap_s)
      .ok();
}

std::string ResampleSummary::BriefReport() const {
  std::ostringstream out;
  out << "resampled " << input_frames << " frames to " << output_frames << " (" << frames_in_gaps
      << " in gaps, " << joints_invalid << " joints invalid)";
  return out.str();
}

Skeleton3DSequence ResampleSkeleton3D(const Skeleton3DSequence& sequence,
                                      const ResampleOptions& options,
                                      ResampleSummary* summary) {
  ThrowIfInvalid(options, "ResampleSkeleton3D: invalid options: ");
  ValidateSkeleton3DSequence(sequence, "ResampleSkeleton3D(" + sequence.source + ")");

  ResampleSummary local;
  local.input_frames = static_cast<int>(sequence.frames.size());
  Skeleton3DSequence out;
  out.source = sequence.source;
  out.rate_hz = options.rate_hz;
  const auto& in = sequence.frames;
  if (!in.empty()) {
    const double t0 = in.front().t_s;
    const double t_last = in.back().t_s;
    // A tolerance of a nanosecond keeps t_last itself when it lies on the
    // grid despite rounding in k / rate_hz.
    const long long n = static_cast<long long>(std::floor((t_last - t0) * options.rate_hz + 1e-9));
    std::size_t right = 0;  // first input frame with t_s >= t
    for (long long k = 0; k <= n; ++k) {
      const double t = t0 + static_cast<double>(k) / options.rate_hz;
      while (right + 1 < in.size() && in[right].t_s < t - 1e-9) ++right;
      Skeleton3D sample;
      sample.t_s = t;
      sample.frame = k;
      if (std::abs(in[right].t_s - t) <= 1e-9) {
        sample.joints = in[right].joints;
        for (const Joint3D& j : sample.joints) local.joints_invalid += j.valid ? 0 : 1;
      } else {
        const Skeleton3D& a = in[right - 1];
        const Skeleton3D& b = in[right];
        if (b.t_s - a.t_s > options.max_gap_s) {
          ++local.frames_in_gaps;
          local.joints_invalid += kNumKinectJoints;
        } else {
          const double w = (t - a.t_s) / (b.t_s - a.t_s);
          for (int j = 0; j < kNumKinectJoints; ++j) {
            const Joint3D& ja = a.joints[j];
            const Joint3D& jb = b.joints[j];
            if (ja.valid && jb.valid) {
              sample.joints[j].p_kinect = (1.0 - w) * ja.p_kinect + w * jb.p_kinect;
              sample.joints[j].confidence = (1.0 - w) * ja.confidence + w * jb.confidence;
              sample.joints[j].valid = true;
            } else {
              ++local.joints_invalid;
            }
          }
        }
      }
      out.frames.push_back(sample);
    }
  }
  local.output_frames = static_cast<int>(out.frames.size());
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace bcm::evaluation
