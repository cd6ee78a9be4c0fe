#include "bcm/evaluation/map/map_experiment.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/perception/behavior.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

namespace bcm::evaluation {
namespace {

namespace sim = bcm::simulation;
using cognition::CognitiveMap;
using cognition::Decision;
using cognition::PersonInterval;
using perception::BodyBehavior;
using perception::HandBehavior;

// The centre of a hand behavior's synthetic LMA features: 0.3 apart per
// behavior in every feature, plus a fixed per-feature offset in [0, 0.1).
// Classes this separated test how the map uses hand features, not how well
// the features separate behaviors (docs/hand-behavior.md measures that).
double HandLevel(int hand, int feature) {
  const double v = std::sin((feature + 1) * 78.233) * 43758.5453;
  return 0.3 * hand + 0.1 * (v - std::floor(v));
}

// 1 s of ground truth of one person.
struct Accumulator {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_sum = Eigen::Vector2d::Zero();
  int samples = 0, walking = 0;
  std::array<int, perception::kNumBodyBehaviors> body{};
  std::array<int, perception::kNumHandBehaviors> hand{};
};

struct Interval {
  int id = 0;
  PersonInterval in;
  bool walking = false;
  HandBehavior hand = HandBehavior::kNone;
};

class Runner {
 public:
  Runner(const MapExperimentOptions& o, MapExperimentResult* r)
      : o_(o), r_(*r), rng_(o.seed * 7919 + 17) {}

  // Runs one simulator over [t_offset, t_offset + duration); `judge_from_s`
  // (simulator time) starts the judging; phase_b counts relearning.
  void Run(const sim::Scenario& scenario,
           std::uint64_t seed,
           double t_offset_s,
           double judge_from_s,
           bool phase_b,
           const std::set<int>& abnormal_ids) {
    sim::Simulator::Options so;
    so.record_observations = false;
    sim::Simulator simulator(so, scenario, seed);
    std::map<int, Accumulator> acc;
    long long second = 0;
    estimation::Pose2 robot;
    auto flush = [&](double t_end) {
      std::vector<Interval> intervals;
      for (auto& [id, a] : acc) {
        if (a.samples < 5) continue;
        Interval iv;
        iv.id = id;
        iv.in.t_s = t_offset_s + t_end;
        const Eigen::Vector2d mean = a.sum / a.samples;
        iv.in.p_map_person =
            mean + Eigen::Vector2d(noise_(rng_), noise_(rng_)) * o_.tracking_sigma_m;
        iv.in.covariance_map =
            o_.tracking_sigma_m * o_.tracking_sigma_m * Eigen::Matrix2d::Identity();
        iv.walking = 2 * a.walking > a.samples;
        iv.in.speed_mps =
            iv.walking ? std::max((a.v_sum / a.samples).norm(), 1.0) : (a.v_sum / a.samples).norm();
        // A second that is partly walking (arriving at or leaving a spot)
        // keeps its mean speed: above pedestrian_speed_mps the map treats it
        // as a pedestrian, as it would a tracked one.
        iv.in.speed_mps = std::min(iv.in.speed_mps, 10.0);
        const int body =
            static_cast<int>(std::max_element(a.body.begin(), a.body.end()) - a.body.begin());
        const double p_true =
            std::uniform_real_distribution<double>(o_.min_true_probability, 0.95)(rng_);
        const double split = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
        int k = 0;
        for (int b = 0; b < perception::kNumBodyBehaviors; ++b) {
          if (b == body) {
            iv.in.body_probabilities[b] = p_true;
          } else {
            iv.in.body_probabilities[b] = (1.0 - p_true) * (k++ == 0 ? split : 1.0 - split);
          }
        }
        iv.hand = static_cast<HandBehavior>(std::max_element(a.hand.begin(), a.hand.end()) -
                                            a.hand.begin());
        perception::LmaInterval x;
        x.t_end_s = iv.in.t_s;
        for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
          Eigen::VectorXd series(o_.map.num_samples);
          for (int s = 0; s < series.size(); ++s) {
            series[s] = HandLevel(static_cast<int>(iv.hand), f) + 0.03 * noise_(rng_);
          }
          x.values[f] = series;
        }
        iv.in.hand_features = x;
        intervals.push_back(std::move(iv));
      }
      acc.clear();
      Process(intervals,
              robot,
              t_offset_s + t_end,
              t_end >= judge_from_s,
              phase_b,
              abnormal_ids,
              t_end - judge_from_s);
    };
    simulator.Run([&](const estimation::LogRecord& record) {
      const auto* gt = std::get_if<estimation::GroundTruthRecord>(&record);
      if (!gt) return;
      const long long s = static_cast<long long>(std::floor(gt->t + 1e-9));
      if (s > second) {
        flush(static_cast<double>(s));
        second = s;
      }
      robot = gt->T_map_base;
      for (const estimation::PersonTruth& p : gt->people) {
        Accumulator& a = acc[p.id];
        a.sum += p.p_map;
        a.v_sum += p.v_map;
        ++a.samples;
        a.walking += p.walking ? 1 : 0;
        ++a.body[static_cast<int>(p.body)];
        ++a.hand[static_cast<int>(p.hand)];
      }
    });
    r_.simulated_s += scenario.duration_s;
  }

 private:
  void Process(const std::vector<Interval>& intervals,
               const estimation::Pose2& robot,
               double t_s,
               bool judge,
               bool phase_b,
               const std::set<int>& abnormal_ids,
               double since_judge_s) {
    CognitiveMap& map = r_.map;
    std::vector<PersonInterval> batch;
    for (const Interval& iv : intervals) {
      PersonInterval in = iv.in;
      // Pedestrians are neither recorded nor judged (as in the paper).
      const bool pedestrian = iv.walking || in.speed_mps > map.options().pedestrian_speed_mps;
      if (!pedestrian && judge) {
        const CognitiveMap::Normality n = map.Judge(in);
        const Decision d = n.decision;
        const bool abnormal_person = abnormal_ids.count(iv.id) > 0;
        if (!phase_b) {
          if (abnormal_person) {
            ++r_.abnormal_intervals;
            ++r_.abnormal_by_visitor[iv.id].first;
            if (d == Decision::kAbnormal) {
              ++r_.abnormal_judged_abnormal;
              ++r_.abnormal_by_visitor[iv.id].second;
            }
          } else {
            ++r_.normal_intervals;
            if (d != Decision::kAbnormal) ++r_.normal_judged_normal;
            if (d == Decision::kUnseen) ++r_.normal_unseen;
            if (d == Decision::kAbnormal) {
              const double thr = map.options().normality_threshold;
              if (n.body < thr) ++r_.false_alarms_body;
              if (n.occupancy < thr) ++r_.false_alarms_occupancy;
              if (n.hand && *n.hand < thr) ++r_.false_alarms_hand;
            }
          }
        } else if (!abnormal_person) {
          const int window = static_cast<int>(since_judge_s / o_.relearn_window_s);
          if (static_cast<int>(windows_.size()) <= window) windows_.resize(window + 1);
          ++windows_[window].first;
          if (d == Decision::kAbnormal) ++windows_[window].second;
        }
        // Judged abnormal: provisional (the long-term map takes it only if
        // change detection re-learns its region; its hands are not learnt).
        if (d == Decision::kAbnormal) in.provisional = true;
      }
      batch.push_back(std::move(in));
    }
    // Seen but empty: the cells ahead of the robot within view range, not
    // near a stationary person (occlusion by objects is ignored).
    std::vector<cognition::CellIndex> empty;
    const double c = map.options().cell_size_m;
    for (int iy = 0; iy < map.cells_y(); ++iy) {
      for (int ix = 0; ix < map.cells_x(); ++ix) {
        const Eigen::Vector2d p = map.CellCenter({ix, iy});
        const Eigen::Vector2d d = p - robot.translation();
        if (d.norm() > o_.view_range_m) continue;
        if (d.dot(Eigen::Vector2d(std::cos(robot.theta()), std::sin(robot.theta()))) < 0) continue;
        bool near_person = false;
        for (const Interval& iv : intervals) {
          if (!iv.walking && (iv.in.p_map_person - p).norm() < 0.5 + c) near_person = true;
        }
        if (!near_person) empty.push_back({ix, iy});
      }
    }
    if (std::isfinite(map.time_s()) && t_s < map.time_s()) return;
    (void)map.Record(batch);
    (void)map.RecordEmpty(empty, t_s);
    if (t_s >= next_change_s_) {  // change detection runs all along, both phases
      const auto changes = map.DetectChanges(t_s);
      if (phase_b) r_.cells_relearnt += changes.cells_relearnt;
      next_change_s_ = t_s + o_.change_period_s;
    }
  }

 public:
  std::vector<std::pair<std::size_t, std::size_t>> windows_;  // (judged, false alarms)

 private:
  const MapExperimentOptions& o_;
  MapExperimentResult& r_;
  std::mt19937_64 rng_;
  double next_change_s_ = 0.0;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

sim::ScriptedVisitor Abnormal(const std::string& label, double arrival_s, sim::ProgramStep act) {
  sim::ScriptedVisitor v;
  v.label = label;
  v.arrival_s = arrival_s;
  v.program = {act, sim::ProgramStep::Make(sim::StepKind::kLeave)};
  return v;
}

// Moves an object (polygon and zone) by `d`.
void Shift(sim::World& world, const std::string& name, const Eigen::Vector2d& d) {
  for (sim::WorldObject& o : world.objects) {
    if (o.name != name) continue;
    for (Eigen::Vector2d& p : o.polygon) p += d;
    o.zone.p_map += d;
    return;
  }
  throw InputError("map eval: the world has no object '" + name + "'");
}

std::string Majority(const std::vector<std::string>& names) {
  std::map<std::string, int> count;
  for (const auto& n : names) ++count[n];
  std::string best;
  int best_count = -1;
  for (const auto& [n, k] : count) {
    if (k > best_count) best = n, best_count = k;
  }
  return best;
}

}  // namespace

cognition::CognitiveMap::Options MapExperimentOptions::DefaultMapOptions() {
  cognition::CognitiveMap::Options o;
  o.occupancy_threshold = 0.01;
  o.change_min_recent_s = 30.0;
  o.change_contradiction = 0.5;
  return o;
}

bool MapExperimentOptions::IsValid(std::string* why) const {
  // Values print as std::to_string writes them.
  auto text = [](double v) { return std::to_string(v); };
  OptionCheck check(why, {"MapExperimentOptions::", " = ", ": "});
  check.Rule(std::isfinite(minutes) && minutes > 0 && minutes <= 24 * 60,
             "minutes",
             text(minutes),
             "must be in (0, 1440]");
  check.Rule(std::isfinite(tracking_sigma_m) && tracking_sigma_m > 0 && tracking_sigma_m < 1,
             "tracking_sigma_m",
             text(tracking_sigma_m),
             "must be in (0, 1)");
  check.Rule(min_true_probability > 1.0 / 3.0 && min_true_probability <= 0.95,
             "min_true_probability",
             text(min_true_probability),
             "must be in (1/3, 0.95]");
  check.Rule(std::isfinite(view_range_m) && view_range_m > 0,
             "view_range_m",
             text(view_range_m),
             "must be > 0");
  check.Rule(std::isfinite(change_period_s) && change_period_s >= 1,
             "change_period_s",
             text(change_period_s),
             "must be >= 1");
  check.Rule(std::isfinite(relearn_window_s) && relearn_window_s > 0,
             "relearn_window_s",
             text(relearn_window_s),
             "must be > 0");
  check.Rule(false_alarm_bound > 0 && false_alarm_bound < 1,
             "false_alarm_bound",
             text(false_alarm_bound),
             "must be in (0, 1)");
  check.Nested(map, "map: ");
  return check.ok();
}

double MapExperimentResult::NormalFraction() const {
  return normal_intervals ? static_cast<double>(normal_judged_normal) / normal_intervals : 0.0;
}
double MapExperimentResult::AbnormalFraction() const {
  return abnormal_intervals ? static_cast<double>(abnormal_judged_abnormal) / abnormal_intervals
                            : 0.0;
}
double MapExperimentResult::FalseAlarmFraction() const {
  return intervals_after_relearn
             ? static_cast<double>(false_alarms_after_relearn) / intervals_after_relearn
             : 0.0;
}

std::string MapExperimentResult::ToJson() const {
  nlohmann::ordered_json j;
  j["normal_judged_normal"] = NormalFraction();
  j["abnormal_judged_abnormal"] = AbnormalFraction();
  j["most_likely"] = {
      {"table", most_likely_table}, {"posters", most_likely_posters}, {"bench", most_likely_bench}};
  j["relearn_s"] = relearn_s;
  j["false_alarms_after_relearn"] = FalseAlarmFraction();
  j["normal_intervals"] = normal_intervals;
  j["normal_unseen"] = normal_unseen;
  j["false_alarms_by_part"] = {{"body", false_alarms_body},
                               {"occupancy", false_alarms_occupancy},
                               {"hand", false_alarms_hand}};
  j["abnormal_intervals"] = abnormal_intervals;
  nlohmann::ordered_json by_visitor = nlohmann::ordered_json::object();
  for (const auto& [id, counts] : abnormal_by_visitor) {
    const auto it = labels.find(id);
    by_visitor[it != labels.end() ? it->second : std::to_string(id)] = {
        {"intervals", counts.first}, {"judged_abnormal", counts.second}};
  }
  j["abnormal_by_visitor"] = by_visitor;
  j["intervals_after_relearn"] = intervals_after_relearn;
  j["cells_relearnt"] = cells_relearnt;
  j["simulated_s"] = simulated_s;
  return j.dump();
}

MapExperimentResult RunMapExperiment(const MapExperimentOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "");
  MapExperimentResult result;
  result.map = CognitiveMap(options.map);
  const double duration_s = std::round(options.minutes * 60.0);
  const double judge_from_s = std::floor(duration_s * 2.0 / 3.0);

  // Phase A: the builtin exhibition without sensors (ground truth only),
  // its random visitors for the whole run, and three scripted abnormal
  // visitors spread over the judged third.
  sim::Scenario a = sim::BuiltinExhibitionScenario();
  a.laser.reset();
  a.camera.reset();
  a.duration_s = duration_s;
  const double third = duration_s - judge_from_s;
  std::set<int> abnormal_ids;
  for (std::size_t i = 0; i < a.scripted.size(); ++i) {
    if (a.scripted[i].label.rfind("abnormal", 0) == 0) abnormal_ids.insert(static_cast<int>(i + 1));
  }
  const std::size_t first_new = a.scripted.size();
  a.scripted.push_back(
      Abnormal("abnormal: sits on the floor of the tour path",
               judge_from_s + 0.1 * third,
               sim::ProgramStep::Make(sim::StepKind::kSit, sim::Place::TourPath(0.55), 30.0)));
  a.scripted.push_back(Abnormal(
      "abnormal: punches at a poster",
      judge_from_s + 0.4 * third,
      sim::ProgramStep::Make(
          sim::StepKind::kStandAndLook, sim::Place::Zone("poster_2"), 20.0, HandBehavior::kPunch)));
  a.scripted.push_back(
      Abnormal("abnormal: stands in the tour path",
               judge_from_s + 0.7 * third,
               sim::ProgramStep::Make(sim::StepKind::kObstruct, sim::Place::TourPath(0.8), 30.0)));
  for (std::size_t i = first_new; i < a.scripted.size(); ++i) {
    abnormal_ids.insert(static_cast<int>(i + 1));
  }
  for (int id : abnormal_ids) result.labels[id] = a.scripted[id - 1].label;
  Runner runner(options, &result);
  runner.Run(a, options.seed, 0.0, judge_from_s, false, abnormal_ids);

  const auto zone_behavior = [&](const std::string& name, const sim::World& world) {
    const auto cell = result.map.CellAt(world.Object(name).zone.p_map);
    if (!cell) return std::string("outside");
    const auto q = result.map.Query(*cell);
    if (!q.frequency_ratio) return std::string("none");
    return std::string(perception::ToString(q.most_likely));
  };
  result.most_likely_table = zone_behavior("table", a.world);
  result.most_likely_bench = zone_behavior("bench", a.world);
  std::vector<std::string> posters;
  for (const std::string& name : a.world.ObjectNames(sim::ObjectKind::kPoster)) {
    posters.push_back(zone_behavior(name, a.world));
  }
  result.most_likely_posters = Majority(posters);

  // Phase B: the table and the bench swap places along the east wall;
  // only random visitors; judged from the start.
  sim::Scenario b = a;
  b.scripted.clear();
  Shift(b.world, "table", {0.0, 2.5});
  Shift(b.world, "bench", {0.0, -2.2});
  b.Validate();
  runner.Run(b, options.seed + 1000003, result.map.time_s() + 1.0, 0.0, true, {});
  const auto& w = runner.windows_;
  int last_bad = -1;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i].first > 0 &&
        static_cast<double>(w[i].second) / w[i].first >= options.false_alarm_bound)
      last_bad = static_cast<int>(i);
  }
  result.relearn_s = (last_bad + 1) * options.relearn_window_s;
  for (std::size_t i = last_bad + 1; i < w.size(); ++i) {
    result.intervals_after_relearn += w[i].first;
    result.false_alarms_after_relearn += w[i].second;
  }
  return result;
}

}  // namespace bcm::evaluation
