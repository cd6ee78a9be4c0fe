#include "bcm/pipeline/options_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/strict_json.h"

#include "options_file_internal.h"

// The field list of every struct is written once, as a Fields(v, o)
// overload that hands each field with its name to a visitor: the names
// visitor (the known keys of a level), the reader and the writer all walk
// the same lists, so the file's keys and the structs cannot drift apart.

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;
namespace per = bcm::perception;
namespace pol = bcm::policy;
namespace cog = bcm::cognition;
using strict_json::Fail;
using strict_json::Json;
using strict_json::Shown;
using OrderedJson = nlohmann::ordered_json;

// A double field that may be +infinity (written and read as "inf").
enum class Inf { kRefused, kAllowed };

template <class E>
struct EnumName {
  E value;
  const char* name;
};

// The enums' names: those of the `bcm smooth` options where it has them.
using SlammotOptions = est::Slammot::Options;
constexpr EnumName<SlammotOptions::Mode> kModes[] = {{SlammotOptions::Mode::kOnline, "online"},
                                                     {SlammotOptions::Mode::kBatch, "batch"}};
constexpr EnumName<SlammotOptions::Tracker> kTrackers[] = {
    {SlammotOptions::Tracker::kFactorGraph, "graph"}, {SlammotOptions::Tracker::kKalman, "kalman"}};
constexpr EnumName<SlammotOptions::StaticMap> kStaticMaps[] = {
    {SlammotOptions::StaticMap::kPoseGraph, "pose-graph"},
    {SlammotOptions::StaticMap::kVoxelMap, "voxel"}};
constexpr EnumName<est::ScanCovariance> kCovariances[] = {
    {est::ScanCovariance::kCostHessian, "cost-hessian"},
    {est::ScanCovariance::kPointToLine, "point-to-line"}};
constexpr EnumName<est::RobustLoss> kLosses[] = {{est::RobustLoss::kNone, "none"},
                                                 {est::RobustLoss::kHuber, "huber"},
                                                 {est::RobustLoss::kCauchy, "cauchy"}};
using Assignment = est::TrackManager::Options::Assignment;
constexpr EnumName<Assignment> kAssignments[] = {{Assignment::kGateCost, "gate-cost"},
                                                 {Assignment::kMostPairs, "most-pairs"}};
using Solver = est::SlammotSmoother::Options::Solver;
constexpr EnumName<Solver> kSolvers[] = {{Solver::kBuiltin, "builtin"}, {Solver::kCeres, "ceres"}};
constexpr EnumName<pol::ProxemicZone> kZones[] = {{pol::ProxemicZone::kIntimate, "intimate"},
                                                  {pol::ProxemicZone::kPersonal, "personal"},
                                                  {pol::ProxemicZone::kSocial, "social"}};

// ---- The field lists, in each struct's order. ----
// FIELD(x) hands o.x under its own name, so a key is always the field's;
// FIELD_WITH(x, a) adds the enum's names or Inf::kAllowed.
#define FIELD(x) v(#x, o.x)
#define FIELD_WITH(x, a) v(#x, o.x, a)

template <class V>
void Fields(V& v, est::ScanFilterOptions& o) {
  FIELD(min_range_m);
  FIELD(max_range_m);
  FIELD(voxel_size_m);
}

template <class V>
void Fields(V& v, est::ScanMatcher::Options& o) {
  FIELD(resolution_m);
  FIELD(sigma_m);
  FIELD(search_window_m);
  FIELD(search_window_rad);
  FIELD(angular_step_rad);
  FIELD(coarse_factor);
  FIELD(refine);
  FIELD(max_refine_iterations);
  FIELD(min_points);
  FIELD(translation_delta_cost);
  FIELD(rotation_delta_cost);
  FIELD_WITH(covariance, kCovariances);
}

template <class V>
void Fields(V& v, est::PoseGraph::Options& o) {
  FIELD_WITH(loop_closure_loss, kLosses);
  FIELD(loop_closure_loss_scale);
  FIELD(max_iterations);
  FIELD(max_solver_time_s);
  FIELD(function_tolerance);
  FIELD(num_threads);
}

// LaserSlam::Options, in two parts (each function under 100 lines).
template <class V>
void SearchFields(V& v, est::LaserSlam::Options& o) {
  FIELD(filter);
  FIELD(matcher);
  FIELD(loop_search_window_m);
  FIELD(loop_search_window_rad);
  FIELD(keyframe_min_distance_m);
  FIELD(keyframe_min_angle_rad);
  FIELD(keyframe_max_interval_s);
  FIELD(tracking_window_m);
  FIELD(tracking_window_rad);
  FIELD(revisit_radius_m);
  FIELD(revisit_angle_rad);
  FIELD(revisit_max_correction_m);
  FIELD(revisit_max_correction_rad);
  FIELD(no_odometry_window_m);
  FIELD(no_odometry_window_rad);
  FIELD(no_odometry_max_time_scale);
  FIELD(global_search_window_m);
  FIELD(global_search_window_rad);
  FIELD(global_search_resolution_m);
  FIELD(global_search_peaks);
  FIELD(global_search_min_separation_m);
  FIELD(global_search_min_separation_rad);
  FIELD(global_search_ambiguity_ratio);
  FIELD(global_search_refine_window_m);
  FIELD(global_search_refine_window_rad);
  FIELD(global_search_submap_scans);
  FIELD(global_search_wide_submap_scans);
  FIELD(global_search_verify_radius_m);
  FIELD(no_odometry_sigma_m);
  FIELD(no_odometry_sigma_rad);
  FIELD(submap_scans);
}

template <class V>
void Fields(V& v, est::LaserSlam::Options& o) {
  SearchFields(v, o);
  FIELD(odometry_sigma_m);
  FIELD(odometry_sigma_rad);
  FIELD(odometry_sigma_m_per_m);
  FIELD(odometry_sigma_rad_per_rad);
  FIELD(match_information_from_matcher);
  FIELD(match_covariance_scale);
  FIELD(min_match_sigma_m);
  FIELD(min_match_sigma_rad);
  FIELD(match_sigma_m);
  FIELD(match_sigma_rad);
  FIELD(loop_sigma_m);
  FIELD(loop_sigma_rad);
  FIELD(min_match_score);
  FIELD(recovery_below_score);
  FIELD(recovery_window_m);
  FIELD(recovery_window_rad);
  FIELD(recovery_min_score);
  FIELD(min_loop_score);
  FIELD(min_loop_normal_spread);
  FIELD(loop_submap_radius);
  FIELD(loop_search_radius_m);
  FIELD(loop_min_index_gap);
  FIELD(loop_search_every);
  FIELD(max_loop_candidates);
  FIELD(max_loop_matches_per_scan);
  FIELD(loop_time_budget_s);
  FIELD(anchor_gap);
  FIELD(anchors_per_scan);
  FIELD(anchor_every);
  FIELD(anchor_submap_scans);
  FIELD(anchor_window_m);
  FIELD(anchor_window_rad);
  FIELD(solve_every_loops);
  FIELD(online_solve_budget_s);
  FIELD(online_max_iterations);
  FIELD(online_function_tolerance);
  FIELD(prior_map_window_m);
  FIELD(prior_map_window_rad);
  FIELD(prior_map_min_score);
  FIELD(prior_map_sigma_m);
  FIELD(prior_map_sigma_rad);
  FIELD(prior_map_initial_sigma_m);
  FIELD(prior_map_initial_sigma_rad);
  FIELD(graph);
}

template <class V>
void Fields(V& v, est::OnlineMapper::Options& o) {
  FIELD(filter);
  FIELD(matcher);
  FIELD(voxel_m);
  FIELD(min_hits);
  FIELD(min_static_span_s);
  FIELD(static_distance_m);
  FIELD(bootstrap_from_unconfirmed);
  FIELD(min_match_score);
  FIELD(min_match_sigma_m);
  FIELD(min_match_sigma_rad);
  FIELD(fallback_match_sigma_m);
  FIELD(fallback_match_sigma_rad);
  FIELD(clear_free_space);
  FIELD(clear_margin_m);
  FIELD(max_voxels);
}

template <class V>
void Fields(V& v, est::PeopleDetector::Options& o) {
  FIELD(max_range_m);
  FIELD(cluster_jump_m);
  FIELD(min_points);
  FIELD(leg_min_width_m);
  FIELD(leg_max_width_m);
  FIELD(leg_pair_max_separation_m);
  FIELD(torso_min_width_m);
  FIELD(torso_max_width_m);
  FIELD(leg_min_bulge_ratio);
  FIELD(torso_min_bulge_ratio);
  FIELD(merged_legs_max_width_m);
  FIELD(merged_legs_min_linearity_m);
  FIELD(static_distance_m);
  FIELD(covariance_floor_m);
  FIELD(single_leg_sd_m);
  FIELD(leg_pair_confidence);
  FIELD(single_leg_confidence);
  FIELD(torso_confidence);
}

template <class V>
void Fields(V& v, est::DynamicPeopleOptions& o) {
  FIELD(link_distance_m);
  FIELD(min_points);
  FIELD(max_extent_m);
  FIELD(max_range_m);
  FIELD(range_edge_margin_m);
  FIELD(surface_offset_m);
  FIELD(sigma_floor_m);
  FIELD(sigma_per_extent);
  FIELD(confidence);
  FIELD(attached_beams);
  FIELD(attached_range_m);
  FIELD(max_dynamic_points);
}

template <class V>
void Fields(V& v, est::CameraDetectionOptions& o) {
  FIELD(min_keypoints);
  FIELD(laser_bearing_gate_rad);
  FIELD(neck_to_ankle_m);
  FIELD(neck_to_hip_m);
  FIELD(min_pixel_height_px);
  FIELD(bearing_sd_rad);
  FIELD(laser_range_sd_m);
  FIELD(size_range_relative_sd);
  FIELD(confidence);
  FIELD(laser);
}

template <class V>
void Fields(V& v, est::TrackManager::Options& o) {
  FIELD(gate_chi2);
  FIELD_WITH(assignment, kAssignments);
  FIELD(max_gate_distance_m);
  FIELD(confirm_hits);
  FIELD(confirm_window_s);
  FIELD(evidence_confirm_hits);
  FIELD(tentative_max_coast_s);
  FIELD(confirmed_max_coast_s);
  FIELD(reacquire_min_s);
  FIELD(reacquire_gate_m);
  FIELD(min_birth_confidence);
  FIELD(birth_exclusion_m);
  FIELD(max_tracks);
  FIELD(allow_camera_births);
  FIELD(max_detection_range_m);
  FIELD(max_detection_time_offset_s);
}

template <class V>
void Fields(V& v, est::SlammotSmoother::Options& o) {
  FIELD_WITH(window_s, Inf::kAllowed);
  FIELD(walking_accel_sd);
  FIELD(stationary_accel_sd);
  FIELD(stationary_speed_sd);
  FIELD_WITH(person_obs_huber_m, Inf::kAllowed);
  FIELD(max_iterations);
  FIELD(function_tolerance);
  FIELD_WITH(solver, kSolvers);
  FIELD(num_threads);
  FIELD(prior_p_sd_m);
  FIELD(prior_v_sd);
  FIELD(fix_robot_heading);
  FIELD(marginal_eigen_tolerance);
}

// `manager` left out: Slammot replaces it with its own `tracking`.
template <class V>
void Fields(V& v, est::KalmanPeopleTracker::Options& o) {
  v.Unlisted(o.manager);
  FIELD(acceleration_sd_mps2);
  FIELD(initial_velocity_sd_mps);
  FIELD(report_coasting_max_s);
}

template <class V>
void Fields(V& v, est::Slammot::Options& o) {
  FIELD_WITH(mode, kModes);
  FIELD_WITH(tracker, kTrackers);
  FIELD_WITH(static_map, kStaticMaps);
  FIELD(slam);
  FIELD(mapper);
  FIELD(detector);
  FIELD(leg_detector_fallback);
  FIELD(dynamic);
  FIELD(camera);
  FIELD(tracking);
  FIELD(smoother);
  FIELD(kalman);
  FIELD(odometry_sigma_m_per_m);
  FIELD(odometry_sigma_rad_per_rad);
  FIELD(odometry_sigma_rad_per_m);
  FIELD(odometry_floor_sigma_m);
  FIELD(odometry_floor_sigma_rad);
  FIELD(track_people);
  FIELD(stationary_speed_mps);
  FIELD(stationary_after_s);
  FIELD(min_map_clearance_m);
  FIELD(walked_min_m);
  FIELD(person_exclusion_radius_m);
  FIELD(seen_free_min_scans);
  FIELD(arrival_evidence);
  FIELD(camera_person_evidence);
  FIELD(report_unproven_tracks);
  FIELD(initial_pose);
  FIELD(initial_sigma_m);
  FIELD(initial_sigma_rad);
  FIELD(covariances);
  FIELD(max_camera_offset_s);
  FIELD(report_coasting_max_s);
  FIELD(min_report_returns);
}

template <class V>
void Fields(V& v, per::IntervalRecorder::Options& o) {
  FIELD(interval_s);
  FIELD(num_samples);
  FIELD(max_gap_s);
  FIELD(time_tolerance_s);
}

template <class V>
void Fields(V& v, TrackBehaviors::Options& o) {
  FIELD(max_gap_s);
  FIELD(switch_rate_hz);
  FIELD(evidence_exponent);
  FIELD(hand_features);
  FIELD(keep_history);
  FIELD(hand_interval);
}

template <class V>
void Fields(V& v, per::HandSimilarity::Options& o) {
  FIELD(slope);
  FIELD(offset);
}

template <class V>
void Fields(V& v, cog::CognitiveMap::Options& o) {
  FIELD(origin_x_m);
  FIELD(origin_y_m);
  FIELD(width_m);
  FIELD(height_m);
  FIELD(cell_size_m);
  FIELD(truncation_sigma);
  FIELD(max_cells_per_interval);
  FIELD(pedestrian_speed_mps);
  FIELD(probability_tolerance);
  FIELD(dirichlet_prior);
  FIELD(occupancy_prior);
  FIELD(credible_level);
  FIELD_WITH(half_life_s, Inf::kAllowed);
  FIELD(recent_half_life_s);
  FIELD(change_radius_cells);
  FIELD(change_min_recent_s);
  FIELD(change_contradiction);
  FIELD(change_window_s);
  FIELD(change_min_visits);
  FIELD(change_visit_gap_s);
  FIELD(max_prototypes);
  FIELD(num_samples);
  FIELD(prototype_merge_similarity);
  FIELD(prototype_min_probability);
  FIELD(hand_densities);
  FIELD(similarity);
  FIELD(frequency_threshold);
  FIELD(occupancy_threshold);
  FIELD(occupancy_smoothing_m);
  FIELD(hand_search_radius_cells);
  FIELD(normality_threshold);
}

template <class V>
void Fields(V& v, cog::ResponseAccumulators::Options& o) {
  FIELD_WITH(half_life_s, Inf::kAllowed);
  FIELD(threshold);
  FIELD(release_fraction);
}

template <class V>
void Fields(V& v, pol::ProxemicZones& o) {
  FIELD(intimate_m);
  FIELD(personal_m);
  FIELD(social_m);
}

template <class V>
void Fields(V& v, pol::PolicyGeometry::Options& o) {
  FIELD(footprint_radius_m);
  FIELD(footprint_polygon);
  FIELD(clearance_m);
  FIELD(person_radius_m);
  FIELD(person_sigma);
  FIELD(corridor_half_width_m);
  FIELD(zones);
  FIELD_WITH(keep_out_zone, kZones);
  FIELD(approach_candidates);
  FIELD(path_weight_per_m);
  FIELD(turn_step_rad);
  FIELD(max_expansions);
}

template <class V>
void Fields(V& v, pol::Policy::Options& o) {
  FIELD(geometry);
  FIELD(approach_timeout_s);
  FIELD(respond_duration_s);
  FIELD(return_timeout_s);
  FIELD(cooldown_s);
  FIELD(refusal_retry_s);
  FIELD(arrive_tolerance_m);
  FIELD(arrive_tolerance_rad);
  FIELD(replan_distance_m);
  FIELD(still_speed_mps);
  FIELD(obstruction_dwell_s);
  FIELD(confirm_timeout_s);
  FIELD(retarget_distance_m);
  FIELD(retarget_grace_s);
  FIELD(ask_to_move_text);
  FIELD(offer_help_text);
  FIELD(warn_text);
}

template <class V>
void Fields(V& v, est::OccupancyGrid::Options& o) {
  FIELD(resolution_m);
  FIELD(hit_log_odds);
  FIELD(miss_log_odds);
  FIELD(min_log_odds);
  FIELD(max_log_odds);
  FIELD(occupied_threshold);
  FIELD(free_threshold);
  FIELD(max_range_m);
  FIELD(margin_m);
}

template <class V>
void Fields(V& v, per::PafDecoder::Options& o) {
  FIELD(upsample_factor);
  FIELD(peak_threshold);
  FIELD(refine_peaks);
  FIELD(num_samples);
  FIELD(paf_sample_threshold);
  FIELD(min_positive_fraction);
  FIELD(max_limb_fraction);
  FIELD(min_parts);
  FIELD(min_mean_score);
}

template <class V>
void Fields(V& v, per::PoseNetwork::Options& o) {
  FIELD(model_path);
  FIELD(prototxt_path);
  FIELD(input_width);
  FIELD(input_height);
  FIELD(letterbox);
  FIELD(input_scale);
  FIELD(input_mean);
  FIELD(input_rgb);
  FIELD(num_threads);
  FIELD(decoder);
}

template <class V>
void Fields(V& v, ImageSkeletons::Options& o) {
  FIELD(network);
  FIELD_WITH(max_rate_hz, Inf::kAllowed);
}

template <class V>
void Fields(V& v, Pipeline::Options& o) {
  FIELD(slammot);
  FIELD(behavior);
  FIELD(map);
  FIELD(responses);
  FIELD(policy);
  FIELD(tour_path_m);
  FIELD(learn_until_s);
  FIELD(decision_period_s);
  FIELD(reorder_latency_s);
  FIELD(occupancy);
  FIELD(unknown_is_obstacle);
  FIELD(obstacle_update_period_s);
  FIELD(seen_range_m);
  FIELD(body_fresh_s);
  FIELD(seen_recent_s);
  FIELD(lenient);
  FIELD(relocalize_every_s);
  FIELD(track_in_saved_map);
  FIELD(smooth_body_beliefs);
  FIELD(image);
}

#undef FIELD
#undef FIELD_WITH

// ---- The visitors. ----

// The keys of one level, in order.
struct KeyNames {
  std::vector<std::string> keys;
  template <class... T>
  void operator()(const char* key, T&&...) {
    keys.emplace_back(key);
  }
  template <class T>
  void Unlisted(T&) {}
};

template <class S>
std::vector<std::string> KnownKeys(S& s) {
  KeyNames names;
  Fields(names, s);
  return names.keys;
}

template <class E, std::size_t N>
std::string EnumList(const EnumName<E> (&names)[N]) {
  std::string list;
  for (const EnumName<E>& n : names) list += std::string(list.empty() ? "" : ", ") + n.name;
  return list;
}

// Reads the members of one JSON object into a struct, each failure a
// strict_json::Violation naming the field's path.
class Reader {
 public:
  Reader(const Json& object, std::string prefix) : object_(object), prefix_(std::move(prefix)) {}

  void operator()(const char* key, double& x, Inf inf = Inf::kRefused) {
    if (const Json* j = Find(key)) {
      if (inf == Inf::kAllowed && j->is_string() && j->get_ref<const std::string&>() == "inf") {
        x = std::numeric_limits<double>::infinity();
      } else if (inf == Inf::kAllowed && !j->is_number()) {
        Fail(Field(key), "expected a number or \"inf\", got " + Type(*j));
      } else {
        x = strict_json::Number(*j, Field(key));
      }
    }
  }
  void operator()(const char* key, int& x) {
    if (const Json* j = Find(key)) x = strict_json::Integer(*j, Field(key));
  }
  void operator()(const char* key, std::size_t& x) {
    if (const Json* j = Find(key)) {
      if (j->is_number_integer() && !j->is_number_unsigned()) {
        Fail(Field(key), "integer " + Shown(*j) + " must be >= 0");
      }
      if (!j->is_number_unsigned()) Fail(Field(key), "expected an integer, got " + Type(*j));
      x = static_cast<std::size_t>(j->get<std::uint64_t>());
    }
  }
  void operator()(const char* key, bool& x) {
    if (const Json* j = Find(key)) x = strict_json::Bool(*j, Field(key));
  }
  void operator()(const char* key, std::string& x) {
    if (const Json* j = Find(key)) x = strict_json::String(*j, Field(key));
  }
  template <std::size_t N>
  void operator()(const char* key, std::array<double, N>& x) {
    if (const Json* j = Find(key)) {
      const std::vector<double> values = Numbers(*j, Field(key), N);
      std::copy(values.begin(), values.end(), x.begin());
    }
  }
  void operator()(const char* key, std::vector<Eigen::Vector2d>& x) {
    if (const Json* j = Find(key)) {
      const std::string field = Field(key);
      std::vector<Eigen::Vector2d> points;
      for (std::size_t i = 0; i < strict_json::Array(*j, field).size(); ++i) {
        const std::vector<double> p = Numbers((*j)[i], strict_json::Index(field, i), 2);
        points.emplace_back(p[0], p[1]);
      }
      x = std::move(points);
    }
  }
  void operator()(const char* key, std::optional<est::Pose2>& x) {
    if (const Json* j = Find(key)) {
      if (j->is_null()) {
        x.reset();
        return;
      }
      const std::vector<double> p = Numbers(*j, Field(key), 3);
      x = est::Pose2(p[0], p[1], p[2]);
    }
  }
  template <class E, std::size_t N>
  void operator()(const char* key, E& x, const EnumName<E> (&names)[N]) {
    if (const Json* j = Find(key)) {
      const std::string& name = strict_json::String(*j, Field(key));
      for (const EnumName<E>& n : names) {
        if (name == n.name) {
          x = n.value;
          return;
        }
      }
      Fail(Field(key), "unknown name " + Shown(*j) + " (known: " + EnumList(names) + ")");
    }
  }
  template <class S>
  void operator()(const char* key, S& x) {
    if (const Json* j = Find(key)) ReadObject(*j, Field(key), x);
  }
  template <class S>
  void operator()(const char* key, std::optional<S>& x) {
    if (const Json* j = Find(key)) {
      if (j->is_null()) {
        x.reset();
        return;
      }
      S value = x.value_or(S{});
      ReadObject(*j, Field(key), value);
      x = std::move(value);
    }
  }

  template <class T>
  void Unlisted(T&) {}

  // The object's keys checked against the struct's fields, then read.
  template <class S>
  static void ReadObject(const Json& j, const std::string& field, S& x) {
    strict_json::Object(j, field);
    const std::vector<std::string> known = KnownKeys(x);
    for (const auto& item : j.items()) {
      if (std::find(known.begin(), known.end(), item.key()) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        Fail(strict_json::Join(field, item.key()),
             "unknown key '" + item.key() + "' (known: " + list + ")");
      }
    }
    Reader reader(j, field);
    Fields(reader, x);
  }

 private:
  const Json* Find(const char* key) const {
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  std::string Field(const char* key) const { return strict_json::Join(prefix_, key); }
  static std::string Type(const Json& j) { return std::string(j.type_name()) + " " + Shown(j); }
  // An array of exactly n finite numbers.
  static std::vector<double> Numbers(const Json& j, const std::string& field, std::size_t n) {
    strict_json::Array(j, field);
    if (j.size() != n) {
      Fail(field,
           "expected an array of " + std::to_string(n) + " numbers, got " +
               std::to_string(j.size()) + " elements " + Shown(j));
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < n; ++i) {
      values.push_back(strict_json::Number(j[i], strict_json::Index(field, i)));
    }
    return values;
  }

  const Json& object_;
  std::string prefix_;
};

// Writes every field of a struct as the members of one JSON object.
class Writer {
 public:
  explicit Writer(OrderedJson& out) : out_(out) {}

  void operator()(const char* key, double& x, Inf = Inf::kRefused) { out_[key] = Number(x); }
  void operator()(const char* key, int& x) { out_[key] = x; }
  void operator()(const char* key, std::size_t& x) { out_[key] = static_cast<std::uint64_t>(x); }
  void operator()(const char* key, bool& x) { out_[key] = x; }
  void operator()(const char* key, std::string& x) { out_[key] = x; }
  template <std::size_t N>
  void operator()(const char* key, std::array<double, N>& x) {
    OrderedJson a = OrderedJson::array();
    for (double d : x) a.push_back(Number(d));
    out_[key] = std::move(a);
  }
  void operator()(const char* key, std::vector<Eigen::Vector2d>& x) {
    OrderedJson a = OrderedJson::array();
    for (const Eigen::Vector2d& p : x)
      a.push_back(OrderedJson::array({Number(p.x()), Number(p.y())}));
    out_[key] = std::move(a);
  }
  void operator()(const char* key, std::optional<est::Pose2>& x) {
    out_[key] = x ? OrderedJson::array({Number(x->x()), Number(x->y()), Number(x->theta())})
                  : OrderedJson(nullptr);
  }
  template <class E, std::size_t N>
  void operator()(const char* key, E& x, const EnumName<E> (&names)[N]) {
    const auto it = std::find_if(
        std::begin(names), std::end(names), [&](const EnumName<E>& n) { return n.value == x; });
    BCM_CHECK(it != std::end(names), "field " << key << ": an enum value without a name");
    out_[key] = it->name;
  }
  template <class S>
  void operator()(const char* key, S& x) {
    out_[key] = Object(x);
  }
  template <class S>
  void operator()(const char* key, std::optional<S>& x) {
    out_[key] = x ? Object(*x) : OrderedJson(nullptr);
  }

  template <class T>
  void Unlisted(T&) {}

  template <class S>
  static OrderedJson Object(S& x) {
    OrderedJson object = OrderedJson::object();
    Writer writer(object);
    Fields(writer, x);
    return object;
  }

 private:
  // Finite numbers as numbers; +infinity as "inf" (the fields that allow
  // it), any other non-finite value as its name (the reader refuses it).
  static OrderedJson Number(double x) {
    if (std::isfinite(x)) return x;
    if (std::isnan(x)) return "nan";
    return x > 0 ? "inf" : "-inf";
  }

  OrderedJson& out_;
};

// ---- The field lists against the structs. ----

template <class T, class = void>
struct HasFields : std::false_type {};
template <class T>
struct HasFields<T, std::void_t<decltype(Fields(std::declval<KeyNames&>(), std::declval<T&>()))>>
    : std::true_type {};

template <class S>
void CheckLayout(const std::string& path, S& s, std::vector<std::string>* gaps);

// Walks a struct's field list over its bytes: each field must start where
// the one before ended (up to its alignment) and the last end the struct
// (up to its alignment), so a field missing from the list leaves a gap.
// A bool added into the padding after another small field leaves none.
class LayoutCheck {
 public:
  LayoutCheck(std::string path, const void* object, std::vector<std::string>* gaps)
      : path_(std::move(path)), object_(static_cast<const char*>(object)), gaps_(gaps) {}

  template <class T, class... Extra>
  void operator()(const char* key, T& field, Extra&&...) {
    Next(key, field);
  }
  template <class T>
  void Unlisted(T& field) {
    Next("(left out)", field);
  }
  void Finish(std::size_t size, std::size_t align) {
    if (AlignUp(end_, align) != size) Gap("after '" + last_ + "'", size);
  }

 private:
  static std::size_t AlignUp(std::size_t n, std::size_t align) {
    return (n + align - 1) / align * align;
  }
  void Gap(const std::string& where, std::size_t to) {
    gaps_->push_back((path_.empty() ? std::string("Pipeline::Options") : path_) + ": bytes " +
                     std::to_string(end_) + " to " + std::to_string(to) + " " + where +
                     " are in no field list");
  }
  template <class T>
  void Next(const char* key, T& field) {
    const auto offset = static_cast<std::size_t>(reinterpret_cast<const char*>(&field) - object_);
    if (offset != AlignUp(end_, alignof(T))) Gap(std::string("before '") + key + "'", offset);
    end_ = offset + sizeof(T);
    last_ = key;
    Nested(strict_json::Join(path_, key), field);
  }
  template <class T>
  void Nested(const std::string& path, T& field) {
    if constexpr (HasFields<T>::value) CheckLayout(path, field, gaps_);
  }
  template <class S>
  void Nested(const std::string& path, std::optional<S>&) {
    if constexpr (HasFields<S>::value) {
      S value;
      CheckLayout(path, value, gaps_);
    }
  }

  std::string path_;
  const char* object_;
  std::vector<std::string>* gaps_;
  std::size_t end_ = 0;
  std::string last_;
};

template <class S>
void CheckLayout(const std::string& path, S& s, std::vector<std::string>* gaps) {
  LayoutCheck check(path, &s, gaps);
  Fields(check, s);
  check.Finish(sizeof(S), alignof(S));
}

// ---- Where a field is in the text. ----

// The 1-based line of every value of a JSON text, by the field path the
// reader uses ("a.b", "a[2]"): an object member's is the line of its key,
// an array element's the line where it starts. For a text that is JSON
// (a text that is not gives lines that may be wrong, never a failure).
class FieldLines {
 public:
  explicit FieldLines(const std::string& text) { Scan(text); }

  // The line of `field` or of its nearest enclosing field; 0 if none.
  std::size_t Of(std::string field) const {
    while (!field.empty()) {
      if (const auto it = lines_.find(field); it != lines_.end()) return it->second;
      const std::size_t cut = field.find_last_of(".[");
      field.resize(cut == std::string::npos ? 0 : cut);
    }
    return 0;
  }

 private:
  struct Level {
    bool array = false;
    std::string path;
    std::size_t index = 0;
    std::string key;
  };

  void Scan(const std::string& text) {
    std::vector<Level> stack;
    std::size_t line = 1;
    bool expect_key = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (c == '\n') {
        ++line;
      } else if (c == ',' && !stack.empty()) {
        if (stack.back().array) ++stack.back().index;
        expect_key = !stack.back().array;
      } else if ((c == '}' || c == ']') && !stack.empty()) {
        stack.pop_back();
      } else if (c == '"' && expect_key && !stack.empty()) {
        const std::size_t end = StringEnd(text, i);
        Level& top = stack.back();
        const Json key = Json::parse(text.substr(i, end - i), nullptr, false);
        top.key = key.is_string() ? key.get<std::string>() : text.substr(i + 1, end - i - 2);
        lines_[strict_json::Join(top.path, top.key)] = line;
        expect_key = false;
        i = end - 1;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != ':') {
        std::string path;
        if (!stack.empty()) {
          const Level& top = stack.back();
          path = top.array ? strict_json::Index(top.path, top.index)
                           : strict_json::Join(top.path, top.key);
          if (top.array) lines_[path] = line;
        }
        if (c == '{' || c == '[') {
          stack.push_back(Level{c == '[', path, 0, {}});
          expect_key = c == '{';
        } else if (c == '"') {
          i = StringEnd(text, i) - 1;
        } else {
          while (i + 1 < text.size() &&
                 std::string_view(",]} \t\r\n").find(text[i + 1]) == std::string_view::npos) {
            ++i;
          }
        }
      }
    }
  }

  // One past the closing quote of the string starting at `open`.
  static std::size_t StringEnd(const std::string& text, std::size_t open) {
    std::size_t i = open + 1;
    while (i < text.size() && text[i] != '"') i += text[i] == '\\' ? 2 : 1;
    return i + 1;
  }

  std::map<std::string, std::size_t> lines_;
};

// The text parsed strictly, each refusal a ParseError at its line.
Json ParseText(const std::string& json_text, const std::string& source) {
  try {
    strict_json::Parser parser;
    return parser.Parse(json_text);
  } catch (const strict_json::SyntaxError& e) {
    // A repeated key or (byte 0) a number beyond the double range, nlohmann's
    // out_of_range: the text is JSON otherwise, its fields can be located.
    if (e.repeated_key) {
      throw ParseError(source, FieldLines(json_text).Of(e.field), e.field, e.message);
    }
    if (e.byte == 0) {
      throw ParseError(source,
                       FieldLines(json_text).Of(e.field),
                       e.field,
                       e.message + ": not a finite number (every number must be finite)");
    }
    throw ParseError(
        source, strict_json::LineAt(json_text, e.byte), e.field, "JSON syntax error: " + e.message);
  }
}

}  // namespace

namespace internal {

std::vector<std::string> OptionFieldGaps() {
  Pipeline::Options options;
  std::vector<std::string> gaps;
  CheckLayout("", options, &gaps);
  return gaps;
}

}  // namespace internal

Pipeline::Options ParsePipelineOptions(const std::string& json_text,
                                       const std::string& source,
                                       const Pipeline::Options& base) {
  const Json j = ParseText(json_text, source);
  Pipeline::Options options = base;
  try {
    if (!j.is_object()) {
      Fail("",
           "expected one JSON object (the options, nested as Pipeline::Options), got " +
               std::string(j.type_name()));
    }
    Reader::ReadObject(j, "", options);
  } catch (const strict_json::Violation& v) {
    throw ParseError(source, FieldLines(json_text).Of(v.field), v.field, v.message);
  }
  std::string why;
  if (!options.IsValid(&why)) {
    throw ParseError(source, 0, "", "the options are not valid (Pipeline::Options): " + why);
  }
  return options;
}

Pipeline::Options LoadPipelineOptions(const std::string& path, const Pipeline::Options& base) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw IoError(path + ": a directory, not an options file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the options file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": cannot read the options file");
  return ParsePipelineOptions(text, path, base);
}

std::string PipelineOptionsToJson(const Pipeline::Options& options) {
  Pipeline::Options copy = options;  // the visitors take the fields by reference
  return Writer::Object(copy).dump(2) + "\n";
}

void WritePipelineOptions(const std::string& path, const Pipeline::Options& options) {
  WriteFileAtomically(path, PipelineOptionsToJson(options));
}

}  // namespace bcm::pipeline
