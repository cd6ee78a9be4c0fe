#include "pipeline.h"

#include <chrono>
#include <cmath>
#include <ctime>

namespace bcm::tour_guide {
namespace {

namespace cog = bcm::cognition;
namespace est = bcm::estimation;
namespace pol = bcm::policy;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

cog::CognitiveMap::Options MapOptions(const simulation::World& world) {
  cog::CognitiveMap::Options o;
  o.origin_x_m = world.extent_min.x();
  o.origin_y_m = world.extent_min.y();
  o.width_m = world.extent_max.x() - world.extent_min.x();
  o.height_m = world.extent_max.y() - world.extent_min.y();
  // As the map experiment (evaluation/include/bcm/evaluation/map/map_experiment.h): an exhibit's
  // cell holds someone a few per cent of the time it is seen, the default 0.05 calls the exhibits
  // empty.
  o.occupancy_threshold = 0.01;
  return o;
}

cog::ResponseAccumulators::Options AccumulatorOptions(const PipelineOptions& p) {
  cog::ResponseAccumulators::Options o;
  o.threshold = p.response_threshold;
  return o;
}

}  // namespace

StageTime& StageTime::operator+=(const StageTime& o) {
  wall_s += o.wall_s;
  cpu_s += o.cpu_s;
  return *this;
}

StageTime StageTime::operator-(const StageTime& o) const {
  StageTime d;
  d.wall_s = wall_s - o.wall_s;
  d.cpu_s = cpu_s - o.cpu_s;
  return d;
}

StageTime StageNow() {
  StageTime t;
  t.wall_s = Seconds(Clock::now().time_since_epoch());
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  t.cpu_s = ts.tv_sec + 1e-9 * ts.tv_nsec;
  return t;
}

pol::ObstacleMap Obstacles(const simulation::World& world) {
  const double res = 0.05;
  const Eigen::Vector2d size = world.extent_max - world.extent_min;
  const int w = static_cast<int>(std::ceil(size.x() / res));
  const int h = static_cast<int>(std::ceil(size.y() / res));
  pol::ObstacleMap map(w, h, res, world.extent_min);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      if (!world.IsFree(map.CellCenter(ix, iy), 0.5 * res)) map.SetOccupied(ix, iy, true);
    }
  }
  return map;
}

Pipeline::Pipeline(const simulation::World& world,
                   const PipelineOptions& options,
                   const TrackBodyClassifiers* classifiers)
    : options_(options),
      classifiers_(classifiers),
      obstacles_(Obstacles(world)),
      map_(MapOptions(world)),
      accumulators_(map_.cells_x(), map_.cells_y(), AccumulatorOptions(options)),
      policy_(obstacles_, world.tour_path) {}

std::vector<pol::Command> Pipeline::Tick(double t,
                                         const est::Slammot& slammot,
                                         const std::vector<est::PersonTruth>& truth) {
  // People: the camera-seen tracks.
  const StageTime t1 = StageNow();
  const std::vector<est::TrackState> tracks = slammot.CurrentPeople();
  const est::Pose2 T_map_robot = slammot.CurrentRobotPose();
  std::vector<cog::PersonInterval> intervals;
  std::vector<bool> fresh_now;  // per interval: body observed within body_fresh_s
  people_.clear();
  std::vector<Eigen::Vector2d> all_tracks;  // not seen empty
  for (const est::TrackState& tr : tracks) {
    all_tracks.push_back(tr.p_map);
    // The body behavior: the GRU-DHN's mean over the track's last second
    // of camera windows, 1/3 each while none was classified. Learning
    // records only seconds whose behavior was observed (fresh).
    const std::optional<double> classified = classifiers_->LastClassified(tr.id);
    const bool fresh = classified && t - *classified <= options_.body_fresh_s;
    const int predicted = static_cast<int>(
        std::max_element(tr.body_probabilities.begin(), tr.body_probabilities.end()) -
        tr.body_probabilities.begin());
    const est::PersonTruth* nearest = nullptr;
    double best = 0.5;  // m
    for (const est::PersonTruth& p : truth) {
      const double d = (p.p_map - tr.p_map).norm();
      if (d < best) best = d, nearest = &p;
    }
    if (fresh && nearest && !nearest->walking)
      ++confusion_[static_cast<int>(nearest->body)][predicted];
    perception::BodyProbabilities body{};
    const double sum = (tr.body_probabilities[0] + tr.body_probabilities[1]) +
                       tr.body_probabilities[2];  // 1 to float rounding (the float GRU-DHN path)
    for (int k = 0; k < perception::kNumBodyBehaviors; ++k)
      body[k] = tr.body_probabilities[k] / sum;
    Eigen::Matrix2d cov = 0.5 * (tr.covariance_map + tr.covariance_map.transpose());
    if (!cov.allFinite() || cov.trace() <= 0) cov = 0.01 * Eigen::Matrix2d::Identity();
    cog::PersonInterval in;
    in.t_s = t;
    in.p_map_person = tr.p_map;
    in.covariance_map = cov + 1e-6 * Eigen::Matrix2d::Identity();
    in.body_probabilities = body;
    in.speed_mps = tr.v_map.norm();
    if (options_.hand_features)
      in.hand_features = classifiers_->HandInterval(tr.id, t, options_.body_fresh_s);
    intervals.push_back(in);
    fresh_now.push_back(fresh);
    pol::TrackedPerson p;
    p.id = tr.id;
    p.t_s = t;
    p.p_map = tr.p_map;
    p.covariance_map = cov;
    p.v_map_mps = tr.v_map;
    p.body_probabilities = body;
    // A laser-only track may be a ghost of the static map, or lag behind
    // someone who left: the policy speaks only to people the camera sees
    // (a skeleton associated within the last seen_recent_s).
    const std::optional<double> seen = classifiers_->LastSeen(tr.id);
    p.seen_by_camera = seen && t - *seen <= options_.seen_recent_s;
    people_.push_back(p);
  }

  // Cognitive map.
  std::vector<pol::PersonJudgement> judgements;
  std::vector<pol::PersonEvent> events;
  if (learning(t)) {
    std::vector<cog::PersonInterval> observed;
    for (std::size_t i = 0; i < intervals.size(); ++i) {
      if (fresh_now[i]) observed.push_back(intervals[i]);
    }
    (void)map_.Record(observed);
    // Seen but empty: the cells in the camera's view (seen_range_m,
    // seen_half_fov_rad) not near a track (occlusion by objects ignored,
    // as the map experiment).
    std::vector<cog::CellIndex> empty;
    const double c = map_.options().cell_size_m;
    const est::Pose2 T_map_camera = T_map_robot * options_.T_base_camera;
    const double cos_half_fov = std::cos(options_.seen_half_fov_rad);
    const Eigen::Vector2d axis(std::cos(T_map_camera.theta()), std::sin(T_map_camera.theta()));
    for (int iy = 0; iy < map_.cells_y(); ++iy) {
      for (int ix = 0; ix < map_.cells_x(); ++ix) {
        const Eigen::Vector2d p = map_.CellCenter({ix, iy});
        const Eigen::Vector2d d = p - T_map_camera.translation();
        const double r = d.norm();
        if (r > options_.seen_range_m || d.dot(axis) < r * cos_half_fov) continue;
        bool near = false;
        for (const Eigen::Vector2d& q : all_tracks) near |= (q - p).norm() < 0.5 + c;
        if (!near) empty.push_back({ix, iy});
      }
    }
    (void)map_.RecordEmpty(empty, t);
    map_time_ += StageNow() - t1;
    return {};
  }
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const auto cell = map_.CellAt(intervals[i].p_map_person);
    if (!cell) continue;
    // Pedestrians are not judged (as in the paper).
    if (intervals[i].speed_mps > map_.options().pedestrian_speed_mps) continue;
    const cog::CognitiveMap::Normality n = map_.Judge(intervals[i]);
    judgements.push_back({people_[i].id, *cell, n});
    if (n.decision == cog::Decision::kAbnormal) {
      if (auto e = accumulators_.Add(*cell, t, 1.0 - n.score))
        events.push_back({people_[i].id, *e});
    }
  }
  map_time_ += StageNow() - t1;

  // Policy.
  const StageTime t2 = StageNow();
  pol::PolicyInput pin;
  pin.t_s = t;
  pin.T_map_robot = T_map_robot;
  pin.touring = true;
  pin.people = people_;
  pin.judgements = judgements;
  pin.events = events;
  (void)policy_.Tick(pin);
  std::vector<pol::Command> commands = policy_.TakeCommands();
  policy_time_ += StageNow() - t2;
  return commands;
}

}  // namespace bcm::tour_guide
