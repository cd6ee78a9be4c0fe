#include "bcm/evaluation/slam/trajectory_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::evaluation {

void WriteTumTrajectory(const std::string& path,
                        const std::vector<double>& t_s,
                        const std::vector<estimation::Pose2>& T_world_base) {
  if (t_s.size() != T_world_base.size()) {
    throw InputError("WriteTumTrajectory: " + std::to_string(t_s.size()) + " times but " +
                     std::to_string(T_world_base.size()) + " poses for '" + path + "'");
  }
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !T_world_base[i].IsFinite()) {
      throw InputError("WriteTumTrajectory: pose " + std::to_string(i) + " for '" + path +
                       "' is not finite");
    }
  }
  std::string content = "# timestamp x y z qx qy qz qw\n";
  char buf[256];
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    const estimation::Pose2& T = T_world_base[i];
    std::snprintf(buf,
                  sizeof(buf),
                  "%.6f %.9g %.9g 0 0 0 %.9g %.9g\n",
                  t_s[i],
                  T.x(),
                  T.y(),
                  std::sin(T.theta() / 2.0),
                  std::cos(T.theta() / 2.0));
    content += buf;
  }
  WriteFileAtomically(path, content);
}

TumTrajectory ReadTumTrajectory(const std::string& path) {
  RequireRegularFile(path, "TUM trajectory");
  LineReader reader(path);
  TumTrajectory out;
  out.path = path;
  std::string text;
  static const char* kFields[] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
  while (reader.Next(&text)) {
    const auto tokens = SplitWhitespace(text);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (tokens.size() != 8) {
      throw ParseError(
          path,
          reader.line_number(),
          "",
          "expected 8 tokens 't x y z qx qy qz qw', got " + std::to_string(tokens.size()));
    }
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = ParseDouble(tokens[k], reader.Where(kFields[k]));
    if (std::abs(v[3]) > 1e-6) {
      throw ParseError(
          path,
          reader.line_number(),
          "z",
          "z " + std::string(tokens[3]) + " is out of the plane (|z| must be <= 1e-6 m)");
    }
    for (int k : {4, 5}) {
      if (std::abs(v[k]) > 1e-6) {
        throw ParseError(path,
                         reader.line_number(),
                         kFields[k],
                         std::string(kFields[k]) + " " + std::string(tokens[k]) +
                             " is not a rotation about z (must be |.| <= 1e-6)");
      }
    }
    const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (std::abs(norm - 1.0) > 1e-3) {
      throw ParseError(path,
                       reader.line_number(),
                       "qw",
                       "quaternion norm " + std::to_string(norm) + " is not 1 (within 1e-3)");
    }
    if (!out.t_s.empty() && v[0] < out.t_s.back()) ++out.time_regressions;
    out.t_s.push_back(v[0]);
    out.T_world_base.emplace_back(v[1], v[2], 2.0 * std::atan2(v[6], v[7]));
    out.line.push_back(reader.line_number());
  }
  if (out.t_s.empty()) throw ParseError(path, 0, "", "no pose in the trajectory file");
  return out;
}

AteResult AbsoluteTrajectoryError(const std::vector<estimation::Pose2>& reference,
                                  const std::vector<estimation::Pose2>& estimate) {
  if (reference.size() != estimate.size()) {
    throw InputError("AbsoluteTrajectoryError: " + std::to_string(reference.size()) +
                     " reference poses but " + std::to_string(estimate.size()) + " estimated");
  }
  if (reference.size() < 2) {
    throw InputError("AbsoluteTrajectoryError: " + std::to_string(reference.size()) +
                     " poses (need at least 2)");
  }
  for (std::size_t i = 0; i < reference.size(); ++i) {
    if (!reference[i].IsFinite() || !estimate[i].IsFinite()) {
      throw InputError("AbsoluteTrajectoryError: pose " + std::to_string(i) + " is not finite");
    }
  }
  const double n = static_cast<double>(reference.size());
  Eigen::Vector2d cr = Eigen::Vector2d::Zero(), ce = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < reference.size(); ++i) {
    cr += reference[i].translation() / n;
    ce += estimate[i].translation() / n;
  }
  // Rotation maximising sum r_i . R e_i over the centred positions: in 2D
  // the angle of sum (e . r, e x r).
  double sc = 0.0, ss = 0.0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const Eigen::Vector2d r = reference[i].translation() - cr;
    const Eigen::Vector2d e = estimate[i].translation() - ce;
    sc += e.dot(r);
    ss += e.x() * r.y() - e.y() * r.x();
  }
  const double theta = std::atan2(ss, sc);
  const estimation::Pose2 R(0.0, 0.0, theta);
  const estimation::Pose2 T(cr - R.rotation() * ce, theta);
  AteResult out;
  out.n = reference.size();
  out.T_reference_estimate = T;
  double sum2 = 0.0, sum = 0.0, rot2 = 0.0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const estimation::Pose2 aligned = T * estimate[i];
    const double e = (aligned.translation() - reference[i].translation()).norm();
    sum2 += e * e;
    sum += e;
    out.max_m = std::max(out.max_m, e);
    const double dr = estimation::WrapAngle(aligned.theta() - reference[i].theta()) * 180.0 / M_PI;
    rot2 += dr * dr;
  }
  out.rmse_m = std::sqrt(sum2 / n);
  out.mean_m = sum / n;
  out.rot_rmse_deg = std::sqrt(rot2 / n);
  return out;
}

}  // namespace bcm::evaluation
