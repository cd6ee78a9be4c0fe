#include "bcm/simulation/robot.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

#include "sim_random.h"

namespace bcm::simulation {
namespace {

using estimation::Pose2;
using estimation::WrapAngle;

bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

double Clamp(double x, double lo, double hi) { return std::max(lo, std::min(hi, x)); }

// Standard normal draw (so that a zero sd needs no special case).
double Gauss(std::mt19937_64* rng) { return internal::Normal01(*rng); }

}  // namespace

std::string_view ToString(RobotMode mode) {
  switch (mode) {
    case RobotMode::kIdle:
      return "idle";
    case RobotMode::kFollowRoute:
      return "follow_route";
    case RobotMode::kGoTo:
      return "go_to";
  }
  BCM_CHECK(false, "RobotMode value " << static_cast<int>(mode));
}

bool OdometryNoise::operator==(const OdometryNoise& o) const {
  return trans_var_per_m == o.trans_var_per_m && trans_var_per_rad == o.trans_var_per_rad &&
         rot_var_per_rad == o.rot_var_per_rad && rot_var_per_m == o.rot_var_per_m;
}

bool Robot::Options::operator==(const Options& o) const {
  return max_v_mps == o.max_v_mps && max_omega_radps == o.max_omega_radps &&
         max_accel_mps2 == o.max_accel_mps2 && max_alpha_radps2 == o.max_alpha_radps2 &&
         lookahead_m == o.lookahead_m && goal_tolerance_m == o.goal_tolerance_m &&
         heading_tolerance_rad == o.heading_tolerance_rad && radius_m == o.radius_m &&
         stop_distance_m == o.stop_distance_m && odometry_noise == o.odometry_noise;
}

bool Robot::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  auto positive = [&check](const char* field, double x) {
    check.Rule(std::isfinite(x) && x > 0.0, field, x, "must be > 0");
  };
  auto non_negative = [&check](const char* field, double x) {
    check.Rule(std::isfinite(x) && x >= 0.0, field, x, "must be >= 0");
  };
  positive("max_v_mps", max_v_mps);
  positive("max_omega_radps", max_omega_radps);
  positive("max_accel_mps2", max_accel_mps2);
  positive("max_alpha_radps2", max_alpha_radps2);
  positive("lookahead_m", lookahead_m);
  positive("goal_tolerance_m", goal_tolerance_m);
  positive("heading_tolerance_rad", heading_tolerance_rad);
  positive("radius_m", radius_m);
  non_negative("stop_distance_m", stop_distance_m);
  const OdometryNoise& n = odometry_noise;
  non_negative("odometry_noise.trans_var_per_m", n.trans_var_per_m);
  non_negative("odometry_noise.trans_var_per_rad", n.trans_var_per_rad);
  non_negative("odometry_noise.rot_var_per_rad", n.rot_var_per_rad);
  non_negative("odometry_noise.rot_var_per_m", n.rot_var_per_m);
  return check.ok();
}

Robot::Robot(const Options& options, const Pose2& T_map_start, std::uint64_t seed)
    : options_(options), T_map_base_(T_map_start), T_odom_base_(T_map_start), rng_(seed) {
  ThrowIfInvalid<std::invalid_argument>(options, "Robot::Options: ");
  if (!T_map_start.IsFinite()) throw InputError("Robot: the start pose is not finite");
}

void Robot::Execute(const RobotCommand& command) {
  switch (command.type) {
    case RobotCommand::Type::kStop:
      mode_ = RobotMode::kIdle;
      break;
    case RobotCommand::Type::kFollowRoute: {
      if (command.route.size() < 2) {
        throw InputError("Robot::Execute: a route needs >= 2 points, got " +
                         std::to_string(command.route.size()));
      }
      for (std::size_t i = 0; i < command.route.size(); ++i) {
        if (!Finite(command.route[i])) {
          throw InputError("Robot::Execute: route point " + std::to_string(i) + " is not finite");
        }
      }
      route_ = command.route;
      loop_ = command.loop;
      // Start on the segment nearest to the robot.
      segment_ = 0;
      double best = 1e300;
      for (std::size_t i = 0; i + 1 < route_.size(); ++i) {
        const Eigen::Vector2d a = route_[i], b = route_[i + 1];
        const Eigen::Vector2d ab = b - a;
        const double len2 = ab.squaredNorm();
        const double u =
            len2 > 0 ? Clamp((T_map_base_.translation() - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const double d = (a + u * ab - T_map_base_.translation()).norm();
        if (d < best - 1e-9) {
          best = d;
          segment_ = i;
        }
      }
      mode_ = RobotMode::kFollowRoute;
      break;
    }
    case RobotCommand::Type::kGoTo:
      if (!command.goal.IsFinite()) throw InputError("Robot::Execute: the goal pose is not finite");
      goal_ = command.goal;
      mode_ = RobotMode::kGoTo;
      break;
  }
  arrived_ = false;
}

Eigen::Vector2d Robot::LookaheadPoint() {
  const Eigen::Vector2d p = T_map_base_.translation();
  const std::size_t last_segment = route_.size() - 2;
  // Move on while the end of the current segment is within the look-ahead.
  for (std::size_t guard = 0; guard < route_.size(); ++guard) {
    if ((route_[segment_ + 1] - p).norm() >= options_.lookahead_m) break;
    if (segment_ < last_segment) {
      ++segment_;
    } else if (loop_) {
      segment_ = 0;
    } else {
      return route_.back();
    }
  }
  // From the projection on the current segment, walk lookahead_m forward.
  const Eigen::Vector2d a = route_[segment_], b = route_[segment_ + 1];
  const Eigen::Vector2d ab = b - a;
  const double len = ab.norm();
  double u = len > 0 ? Clamp((p - a).dot(ab) / (len * len), 0.0, 1.0) : 1.0;
  double remaining = options_.lookahead_m;
  std::size_t s = segment_;
  Eigen::Vector2d q = a + u * ab;
  for (std::size_t guard = 0; guard < 2 * route_.size(); ++guard) {
    const Eigen::Vector2d end = route_[s + 1];
    const double to_end = (end - q).norm();
    if (to_end >= remaining) return q + (end - q) * (remaining / std::max(to_end, 1e-12));
    remaining -= to_end;
    q = end;
    if (s < last_segment) {
      ++s;
    } else if (loop_) {
      s = 0;
    } else {
      return route_.back();
    }
  }
  return q;
}

void Robot::Step(double dt_s, const std::vector<Eigen::Vector2d>& people) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    std::ostringstream s;
    s << "Robot::Step: dt_s = " << dt_s << " must be finite and > 0";
    throw InputError(s.str());
  }
  double v_cmd = 0.0, omega_cmd = 0.0;
  const Eigen::Vector2d p = T_map_base_.translation();
  auto pursue = [&](const Eigen::Vector2d& target, double speed_cap) {
    const Eigen::Vector2d p_base = T_map_base_.inverse() * target;
    const double alpha = std::atan2(p_base.y(), p_base.x());
    const double l = std::max(p_base.norm(), 1e-6);
    if (std::abs(alpha) > M_PI / 3) {  // turn in place first
      v_cmd = 0.0;
      omega_cmd = std::copysign(options_.max_omega_radps, alpha);
      return;
    }
    v_cmd = std::min(options_.max_v_mps, speed_cap);
    omega_cmd = 2.0 * v_cmd * std::sin(alpha) / l;
    if (std::abs(omega_cmd) > options_.max_omega_radps) {
      const double scale = options_.max_omega_radps / std::abs(omega_cmd);
      v_cmd *= scale;
      omega_cmd *= scale;
    }
  };
  if (mode_ == RobotMode::kFollowRoute && !arrived_) {
    const Eigen::Vector2d target = LookaheadPoint();
    const double to_end = (route_.back() - p).norm();
    if (!loop_ && segment_ == route_.size() - 2 && to_end < options_.goal_tolerance_m) {
      arrived_ = true;
    } else {
      const double cap =
          loop_ ? options_.max_v_mps : std::sqrt(2.0 * options_.max_accel_mps2 * to_end);
      pursue(target, cap);
    }
  } else if (mode_ == RobotMode::kGoTo && !arrived_) {
    const double d = (goal_.translation() - p).norm();
    if (d > options_.goal_tolerance_m) {
      pursue(goal_.translation(), std::sqrt(2.0 * options_.max_accel_mps2 * d));
    } else {
      const double err = WrapAngle(goal_.theta() - T_map_base_.theta());
      if (std::abs(err) <= options_.heading_tolerance_rad) {
        arrived_ = true;
      } else {
        omega_cmd = Clamp(2.0 * err, -options_.max_omega_radps, options_.max_omega_radps);
      }
    }
  }
  // Safety stop: a person close ahead holds the robot.
  blocked_ = false;
  if (options_.stop_distance_m > 0.0 && v_cmd > 0.0) {
    for (const Eigen::Vector2d& person : people) {
      const Eigen::Vector2d p_base = T_map_base_.inverse() * person;
      if (p_base.norm() < options_.stop_distance_m + options_.radius_m && p_base.x() > 0.0 &&
          std::abs(std::atan2(p_base.y(), p_base.x())) < M_PI / 3) {
        blocked_ = true;
        v_cmd = 0.0;
        omega_cmd = 0.0;
        break;
      }
    }
  }
  // Acceleration limits.
  const double dv = options_.max_accel_mps2 * dt_s;
  const double dw = options_.max_alpha_radps2 * dt_s;
  v_mps_ = Clamp(v_cmd, v_mps_ - dv, v_mps_ + dv);
  omega_radps_ = Clamp(omega_cmd, omega_radps_ - dw, omega_radps_ + dw);

  // Exact unicycle integration over dt.
  const double theta = T_map_base_.theta();
  const double dtheta = omega_radps_ * dt_s;
  Eigen::Vector2d dp;
  if (std::abs(dtheta) < 1e-9) {
    dp = Eigen::Vector2d(std::cos(theta), std::sin(theta)) * v_mps_ * dt_s;
  } else {
    const double r = v_mps_ / omega_radps_;
    dp = Eigen::Vector2d(r * (std::sin(theta + dtheta) - std::sin(theta)),
                         -r * (std::cos(theta + dtheta) - std::cos(theta)));
  }
  const Pose2 T_map_new(p + dp, theta + dtheta);
  const Pose2 increment = T_map_base_.between(T_map_new);
  T_map_base_ = T_map_new;
  const double d = increment.translation().norm();
  distance_m_ += d;

  // Odometry: the increment with noise growing with the motion.
  const OdometryNoise& n = options_.odometry_noise;
  const double turned = std::abs(increment.theta());
  const double sd_trans = std::sqrt(n.trans_var_per_m * d + n.trans_var_per_rad * turned);
  const double sd_rot = std::sqrt(n.rot_var_per_rad * turned + n.rot_var_per_m * d);
  const Eigen::Vector2d along =
      d > 0 ? Eigen::Vector2d(increment.translation() / d) : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d across(-along.y(), along.x());
  const double n_along = Gauss(&rng_) * sd_trans;
  const double n_across = Gauss(&rng_) * sd_trans * 0.5;
  const double n_rot = Gauss(&rng_) * sd_rot;
  const Pose2 noisy(increment.translation() + n_along * along + n_across * across,
                    increment.theta() + n_rot);
  T_odom_base_ = T_odom_base_ * noisy;
}

}  // namespace bcm::simulation
