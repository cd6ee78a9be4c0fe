#include "bcm/policy/policy.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"

namespace bcm::policy {
namespace {

std::string Fmt(const Eigen::Vector2d& p) { return FormatPoint(p); }

std::string Fmt(const estimation::Pose2& T) {
  return "(" + FormatNumber(T.x()) + ", " + FormatNumber(T.y()) + ", " + FormatNumber(T.theta()) +
         ")";
}

const TrackedPerson* Find(const std::vector<TrackedPerson>& people, int id) {
  for (const auto& p : people) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

std::string KnownIds(const std::vector<TrackedPerson>& people) {
  std::ostringstream os;
  os << people.size() << " tracked people (ids";
  if (people.empty()) os << ": none";
  for (std::size_t i = 0; i < people.size(); ++i) os << (i == 0 ? " " : ", ") << people[i].id;
  os << ")";
  return os.str();
}

template <typename Enum, std::size_t N>
Enum FromName(std::string_view name, const Enum (&all)[N], const char* what) {
  std::string known;
  for (Enum e : all) {
    if (ToString(e) == name) return e;
    known += (known.empty() ? "" : ", ") + std::string(ToString(e));
  }
  throw InputError(std::string(what) + ": unknown name '" + std::string(name) +
                   "' (known: " + known + ")");
}

}  // namespace

std::string_view ToString(PolicyState state) {
  switch (state) {
    case PolicyState::kIdle:
      return "idle";
    case PolicyState::kGuiding:
      return "guiding";
    case PolicyState::kApproach:
      return "approach";
    case PolicyState::kRespond:
      return "respond";
    case PolicyState::kReturn:
      return "return";
  }
  return "unknown";
}

std::string_view ToString(ResponseKind kind) {
  switch (kind) {
    case ResponseKind::kNone:
      return "none";
    case ResponseKind::kWarn:
      return "warn";
    case ResponseKind::kOfferHelp:
      return "offer_help";
    case ResponseKind::kAskToMove:
      return "ask_to_move";
  }
  return "unknown";
}

std::string_view ToString(CommandKind kind) {
  switch (kind) {
    case CommandKind::kGoTo:
      return "go_to";
    case CommandKind::kSay:
      return "say";
    case CommandKind::kStop:
      return "stop";
    case CommandKind::kResumeTour:
      return "resume_tour";
  }
  return "unknown";
}

std::string_view ToString(LogKind kind) {
  switch (kind) {
    case LogKind::kTransition:
      return "transition";
    case LogKind::kRefusal:
      return "refusal";
    case LogKind::kWarn:
      return "warn";
    case LogKind::kRetarget:
      return "retarget";
  }
  return "unknown";
}

PolicyState PolicyStateFromString(std::string_view name) {
  static const PolicyState kAll[] = {PolicyState::kIdle,
                                     PolicyState::kGuiding,
                                     PolicyState::kApproach,
                                     PolicyState::kRespond,
                                     PolicyState::kReturn};
  return FromName(name, kAll, "PolicyStateFromString");
}

ResponseKind ResponseKindFromString(std::string_view name) {
  static const ResponseKind kAll[] = {
      ResponseKind::kNone, ResponseKind::kWarn, ResponseKind::kOfferHelp, ResponseKind::kAskToMove};
  return FromName(name, kAll, "ResponseKindFromString");
}

std::string Command::BriefReport() const {
  std::ostringstream os;
  os << ToString(kind);
  if (kind == CommandKind::kGoTo) os << " " << Fmt(goal);
  if (kind == CommandKind::kSay) os << " \"" << text << "\"";
  if (person_id >= 0) os << " for person " << person_id << " (" << ToString(response) << ")";
  return os.str();
}

std::string LogEntry::ToString() const {
  std::ostringstream os;
  os << "t=" << t_s << " ";
  if (kind == LogKind::kTransition) {
    os << policy::ToString(from) << " -> " << policy::ToString(to);
  } else {
    os << policy::ToString(kind) << " in " << policy::ToString(from);
  }
  if (response != ResponseKind::kNone) os << " (" << policy::ToString(response) << ")";
  if (person_id >= 0) os << " person " << person_id;
  if (cell) os << " cell (" << cell->ix << ", " << cell->iy << ")";
  if (normality_score) os << " score " << *normality_score;
  os << ": " << reason;
  return os.str();
}

std::string TickSummary::BriefReport() const {
  std::ostringstream os;
  os << "t=" << t_s << " " << ToString(state);
  if (target_person) os << " (target " << *target_person << ")";
  os << ": " << candidates << " candidates, " << commands << " commands, " << transitions
     << " transitions, " << refusals << " refusals, " << warnings << " warnings";
  return os.str();
}

bool Policy::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"Policy::Options: "});
  check.Nested(geometry, "geometry: ");
  check.Positive("approach_timeout_s", approach_timeout_s);
  check.Positive("respond_duration_s", respond_duration_s);
  check.Positive("return_timeout_s", return_timeout_s);
  check.NonNegative("cooldown_s", cooldown_s);
  check.Positive("refusal_retry_s", refusal_retry_s);
  check.Positive("arrive_tolerance_m", arrive_tolerance_m);
  check.Positive("replan_distance_m", replan_distance_m);
  check.NonNegative("still_speed_mps", still_speed_mps);
  check.NonNegative("obstruction_dwell_s", obstruction_dwell_s);
  check.NonNegative("retarget_distance_m", retarget_distance_m);
  check.NonNegative("retarget_grace_s", retarget_grace_s);
  check.Positive("confirm_timeout_s", confirm_timeout_s);
  check.InLeftOpenRange("arrive_tolerance_rad", arrive_tolerance_rad, 0.0, M_PI, "(0, pi]");
  check.Require(!ask_to_move_text.empty(), "ask_to_move_text must not be empty");
  check.Require(!offer_help_text.empty(), "offer_help_text must not be empty");
  check.Require(!warn_text.empty(), "warn_text must not be empty");
  return check.ok();
}

namespace {

const Policy::Options& CheckedOptions(const Policy::Options& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "");
  return options;
}

std::vector<Eigen::Vector2d> CheckedPath(std::vector<Eigen::Vector2d> path) {
  if (path.size() < 2) {
    throw InputError("Policy: tour_path_m has " + std::to_string(path.size()) +
                     " points, must have >= 2");
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite()) {
      throw InputError("Policy: tour_path_m[" + std::to_string(i) + "] " + Fmt(path[i]) +
                       " must be finite");
    }
  }
  return path;
}

}  // namespace

Policy::Policy(ObstacleMap map, std::vector<Eigen::Vector2d> tour_path_m)
    : Policy(std::move(map), std::move(tour_path_m), Options()) {}

Policy::Policy(ObstacleMap map, std::vector<Eigen::Vector2d> tour_path_m, const Options& options)
    : options_(CheckedOptions(options)),
      geometry_(std::move(map), options_.geometry),
      tour_path_m_(CheckedPath(std::move(tour_path_m))) {}

void Policy::SetStaticMap(ObstacleMap map) {
  geometry_ = PolicyGeometry(std::move(map), options_.geometry);
}

std::optional<int> Policy::target_person() const {
  if (!target_) return std::nullopt;
  return target_->person_id;
}

std::optional<double> Policy::CooldownUntil(int person_id) const {
  const auto it = cooldown_until_.find(person_id);
  if (it == cooldown_until_.end()) return std::nullopt;
  return it->second;
}

std::vector<Command> Policy::TakeCommands() {
  std::vector<Command> out;
  out.swap(queue_);
  return out;
}

void Policy::SetCommandCallback(std::function<void(const Command&)> callback) {
  callback_ = std::move(callback);
}

void Policy::Validate(const PolicyInput& in) const {
  const std::string where = "Policy::Tick";
  if (!std::isfinite(in.t_s)) throw InputError(where + ": t_s is not finite");
  if (started_ && in.t_s < t_last_s_) {
    std::ostringstream os;
    os << where << ": t_s " << in.t_s << " is before the previous tick's " << t_last_s_
       << " (time must not go backwards)";
    throw InputError(os.str());
  }
  if (!in.T_map_robot.IsFinite()) {
    throw InputError(where + ": T_map_robot " + Fmt(in.T_map_robot) + " must be finite");
  }
  std::set<int> ids;
  for (std::size_t i = 0; i < in.people.size(); ++i) {
    ValidateTrackedPerson(in.people[i], where + " people[" + std::to_string(i) + "]");
    if (!ids.insert(in.people[i].id).second) {
      throw InputError(where + ": people[" + std::to_string(i) + "]: id " +
                       std::to_string(in.people[i].id) + " appears twice (ids must be unique)");
    }
  }
  std::map<int, const PersonJudgement*> judged;
  for (std::size_t i = 0; i < in.judgements.size(); ++i) {
    const PersonJudgement& j = in.judgements[i];
    const std::string at =
        where + ": judgements[" + std::to_string(i) + "]: person " + std::to_string(j.person_id);
    if (!ids.count(j.person_id)) {
      throw InputError(at + " is not among the " + KnownIds(in.people));
    }
    if (!judged.emplace(j.person_id, &j).second) {
      throw InputError(at + " is judged twice in one tick (conflicting judgements)");
    }
    const double s = j.normality.score;
    if (!(std::isfinite(s) && s >= 0.0 && s <= 1.0)) {
      std::ostringstream os;
      os << at << ": normality score " << s << " must be in [0, 1]";
      throw InputError(os.str());
    }
  }
  std::set<int> with_event;
  for (std::size_t i = 0; i < in.events.size(); ++i) {
    const PersonEvent& e = in.events[i];
    const std::string at =
        where + ": events[" + std::to_string(i) + "]: person " + std::to_string(e.person_id);
    if (!ids.count(e.person_id)) {
      throw InputError(at + " is not among the " + KnownIds(in.people));
    }
    if (!with_event.insert(e.person_id).second) {
      throw InputError(at + " has two response events in one tick (conflicting events)");
    }
    if (!std::isfinite(e.event.t_s) || e.event.t_s > in.t_s) {
      std::ostringstream os;
      os << at << ": event time " << e.event.t_s << " must be finite and <= the tick's t_s "
         << in.t_s;
      throw InputError(os.str());
    }
    if (!std::isfinite(e.event.value)) throw InputError(at + ": event value is not finite");
    const auto it = judged.find(e.person_id);
    if (it != judged.end() && it->second->normality.decision == cognition::Decision::kNormal) {
      std::ostringstream os;
      os << at << ": a response event in cell (" << e.event.cell.ix << ", " << e.event.cell.iy
         << ") but judged normal (score " << it->second->normality.score
         << ") in the same tick (conflicting events)";
      throw InputError(os.str());
    }
  }
}

bool Policy::Obstructing(const TrackedPerson& p) const {
  const PathObstruction o = ClosestOnPath(tour_path_m_, p.p_map);
  return o.distance_m - geometry_.PersonRadius(p) < options_.geometry.corridor_half_width_m;
}

std::vector<Policy::Candidate> Policy::Candidates(const PolicyInput& in) const {
  std::vector<Candidate> out;
  for (const auto& p : in.people) {
    const auto cd = cooldown_until_.find(p.id);
    if (cd != cooldown_until_.end() && in.t_s < cd->second) continue;
    const auto rt = retry_after_.find(p.id);
    if (rt != retry_after_.end() && in.t_s < rt->second) continue;
    const PersonJudgement* j = nullptr;
    for (const auto& x : in.judgements) {
      if (x.person_id == p.id) j = &x;
    }
    const PersonEvent* e = nullptr;
    for (const auto& x : in.events) {
      if (x.person_id == p.id) e = &x;
    }
    Candidate c;
    c.person_id = p.id;
    c.distance_m = (p.p_map - in.T_map_robot.translation()).norm();
    if (j) {
      c.cell = j->cell;
      c.normality_score = j->normality.score;
      c.score = j->normality.score;
    }
    if (e) {
      c.cell = e->event.cell;
      c.event_value = e->event.value;
    }
    std::ostringstream why;
    if (Obstructing(p)) {
      const PathObstruction o = ClosestOnPath(tour_path_m_, p.p_map);
      if (e) {
        why << "response event (value " << e->event.value << ") in cell (" << e->event.cell.ix
            << ", " << e->event.cell.iy << ") on the tour path at s = " << o.s_m << " m";
      } else {
        const auto it = obstruct_since_.find(p.id);
        if (it == obstruct_since_.end() || in.t_s - it->second < options_.obstruction_dwell_s) {
          continue;
        }
        why << "judged abnormal (score " << c.score
            << ") standing on the tour path at s = " << o.s_m << " m for " << in.t_s - it->second
            << " s";
      }
      c.kind = ResponseKind::kAskToMove;
    } else if (e) {
      const perception::BodyBehavior b = MostLikelyBehavior(p);
      c.kind =
          b == perception::BodyBehavior::kStand ? ResponseKind::kWarn : ResponseKind::kOfferHelp;
      why << "response event (value " << e->event.value << ") in cell (" << e->event.cell.ix << ", "
          << e->event.cell.iy << ") while " << perception::ToString(b);
    } else {
      continue;
    }
    c.reason = why.str();
    out.push_back(std::move(c));
  }
  return out;
}

bool Policy::Better(const Candidate& a, const Candidate& b) const {
  if (a.kind != b.kind) return a.kind > b.kind;
  if (a.event_value != b.event_value) return a.event_value > b.event_value;
  if (a.score != b.score) return a.score < b.score;
  if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
  return a.person_id < b.person_id;
}

void Policy::Issue(Command command) {
  if (current_) ++current_->commands;
  if (callback_) callback_(command);
  queue_.push_back(std::move(command));
}

void Policy::Transition(double t_s, PolicyState to, const std::string& reason) {
  LogEntry e;
  e.kind = LogKind::kTransition;
  e.t_s = t_s;
  e.from = state_;
  e.to = to;
  if (target_) {
    e.response = target_->kind;
    e.person_id = target_->person_id;
    e.cell = target_->cell;
    e.normality_score = target_->normality_score;
  }
  e.reason = reason;
  log_.push_back(std::move(e));
  if (current_) ++current_->transitions;
  state_ = to;
  state_since_s_ = t_s;
  arrived_unseen_since_.reset();
}

void Policy::Refuse(double t_s, const Candidate& c, const std::string& reason) {
  LogEntry e;
  e.kind = LogKind::kRefusal;
  e.t_s = t_s;
  e.from = e.to = state_;
  e.response = c.kind;
  e.person_id = c.person_id;
  e.cell = c.cell;
  e.normality_score = c.normality_score;
  e.reason = reason;
  log_.push_back(std::move(e));
  if (current_) ++current_->refusals;
}

PolicyState Policy::BaseState(bool touring) const {
  return touring ? PolicyState::kGuiding : PolicyState::kIdle;
}

const TrackedPerson* Policy::Retarget(const PolicyInput& in) {
  if (!target_ || options_.retarget_distance_m <= 0.0) return nullptr;
  const TrackedPerson* best = nullptr;
  double best_d = options_.retarget_distance_m;
  for (const TrackedPerson& q : in.people) {
    if (q.v_map_mps.norm() > options_.still_speed_mps) continue;
    const double d = (q.p_map - target_->last_p_map).norm();
    if (d <= best_d) best_d = d, best = &q;
  }
  if (!best) return nullptr;
  std::ostringstream os;
  os << "track " << target_->person_id << " ended; track " << best->id << ", standing " << best_d
     << " m from its last position " << Fmt(target_->last_p_map) << ", is taken as the same person";
  target_->person_id = best->id;
  LogEntry e;
  e.kind = LogKind::kRetarget;
  e.t_s = in.t_s;
  e.from = e.to = state_;
  e.response = target_->kind;
  e.person_id = best->id;
  e.cell = target_->cell;
  e.normality_score = target_->normality_score;
  e.reason = os.str();
  log_.push_back(std::move(e));
  return best;
}

bool Policy::Arrived(const PolicyInput& in) const {
  if (!goal_ || goal_pending_) return false;
  return (in.T_map_robot.translation() - goal_->translation()).norm() <=
             options_.arrive_tolerance_m &&
         std::abs(estimation::WrapAngle(in.T_map_robot.theta() - goal_->theta())) <=
             options_.arrive_tolerance_rad;
}

bool Policy::TryGoTo(const PolicyInput& in,
                     const estimation::Pose2& goal,
                     const std::string& what) {
  if (!geometry_.PoseFree(goal, in.people)) return false;
  Command c;
  c.kind = CommandKind::kGoTo;
  c.t_s = in.t_s;
  c.goal = goal;
  if (target_) {
    c.person_id = target_->person_id;
    c.response = target_->kind;
  }
  c.text = what;
  const PlanSummary plan = geometry_.ShortestPath(in.T_map_robot.translation(), goal.translation());
  if (plan.found) c.path_m = plan.path_m;
  goal_ = goal;
  goal_pending_ = false;
  Issue(std::move(c));
  return true;
}

bool Policy::StartApproach(const PolicyInput& in, const Candidate& c, const std::string& why) {
  const TrackedPerson* p = Find(in.people, c.person_id);
  BCM_CHECK(p != nullptr, "candidate person " << c.person_id << " not in the tick's people");
  const ApproachSummary a = geometry_.ApproachPose(*p, in.T_map_robot, in.people, tour_path_m_);
  if (!a.pose) {
    Refuse(in.t_s, c, "no safe approach pose: " + a.message);
    retry_after_[c.person_id] = in.t_s + options_.refusal_retry_s;
    return false;
  }
  // Checked again against everyone, right before it is commanded.
  if (!geometry_.PoseFree(*a.pose, in.people)) {
    Refuse(in.t_s, c, "approach pose " + Fmt(*a.pose) + " collides; not commanded");
    retry_after_[c.person_id] = in.t_s + options_.refusal_retry_s;
    return false;
  }
  const bool from_base = state_ == PolicyState::kIdle || state_ == PolicyState::kGuiding;
  std::string reason = why;
  if (from_base) {
    return_pose_ = in.T_map_robot;
    resume_tour_ = state_ == PolicyState::kGuiding;
  } else if (target_) {
    reason = "pre-empts " + std::string(ToString(target_->kind)) + " for person " +
             std::to_string(target_->person_id) + ": " + why;
  } else {
    reason = "pre-empts return: " + why;
  }
  target_ =
      Target{c.kind, c.person_id, p->p_map, p->p_map, c.cell, c.normality_score, std::nullopt};
  Transition(in.t_s, PolicyState::kApproach, reason + "; " + a.message);
  if (from_base && resume_tour_) {
    Command stop;
    stop.kind = CommandKind::kStop;
    stop.t_s = in.t_s;
    stop.person_id = c.person_id;
    stop.response = c.kind;
    Issue(std::move(stop));
  }
  const bool issued = TryGoTo(in, *a.pose, "approach");
  BCM_CHECK(issued, "approach pose checked free was refused");
  return true;
}

void Policy::BeginReturn(const PolicyInput& in, const std::string& reason) {
  if (target_) cooldown_until_[target_->person_id] = in.t_s + options_.cooldown_s;
  Transition(in.t_s, PolicyState::kReturn, reason);
  target_.reset();
  if (!TryGoTo(in, return_pose_, "return")) {
    goal_pending_ = true;
    goal_ = return_pose_;
    Candidate none;
    Refuse(in.t_s,
           none,
           "return pose " + Fmt(return_pose_) +
               " collides with a person or an obstacle; not commanded, waiting");
    Command stop;
    stop.kind = CommandKind::kStop;
    stop.t_s = in.t_s;
    Issue(std::move(stop));
  }
}

TickSummary Policy::Tick(const PolicyInput& in) {
  Validate(in);
  TickSummary summary;
  summary.t_s = in.t_s;
  current_ = &summary;
  struct ResetCurrent {  // current_ never outlives the summary, even on an InvariantError
    TickSummary*& current;
    ~ResetCurrent() { current = nullptr; }
  } reset{current_};
  started_ = true;
  t_last_s_ = in.t_s;

  // Who has been judged abnormal while standing in the corridor, since when.
  std::map<int, double> since;
  for (const auto& p : in.people) {
    bool abnormal = false;
    for (const auto& j : in.judgements) {
      if (j.person_id == p.id) abnormal = j.normality.decision == cognition::Decision::kAbnormal;
    }
    if (abnormal && p.v_map_mps.norm() <= options_.still_speed_mps && Obstructing(p)) {
      const auto it = obstruct_since_.find(p.id);
      since[p.id] = it != obstruct_since_.end() ? it->second : in.t_s;
    }
  }
  obstruct_since_ = std::move(since);

  if ((state_ == PolicyState::kIdle || state_ == PolicyState::kGuiding) &&
      state_ != BaseState(in.touring)) {
    Transition(in.t_s, BaseState(in.touring), in.touring ? "tour started" : "tour stopped");
  }

  const std::vector<Candidate> candidates = Candidates(in);
  summary.candidates = candidates.size();
  const Candidate* best = nullptr;
  for (const auto& c : candidates) {
    if (c.kind != ResponseKind::kAskToMove && c.kind != ResponseKind::kOfferHelp) continue;
    if (!best || Better(c, *best)) best = &c;
  }
  const bool in_base = state_ == PolicyState::kIdle || state_ == PolicyState::kGuiding;
  if (in_base) {
    for (const auto& c : candidates) {
      if (c.kind != ResponseKind::kWarn) continue;
      const TrackedPerson* warned = Find(in.people, c.person_id);
      if (warned && !warned->seen_by_camera) continue;  // not spoken to a laser-only track
      Command say;
      say.kind = CommandKind::kSay;
      say.t_s = in.t_s;
      say.text = options_.warn_text;
      say.person_id = c.person_id;
      say.response = ResponseKind::kWarn;
      Issue(std::move(say));
      LogEntry e;
      e.kind = LogKind::kWarn;
      e.t_s = in.t_s;
      e.from = e.to = state_;
      e.response = ResponseKind::kWarn;
      e.person_id = c.person_id;
      e.cell = c.cell;
      e.normality_score = c.normality_score;
      e.reason = c.reason;
      log_.push_back(std::move(e));
      ++summary.warnings;
      cooldown_until_[c.person_id] = in.t_s + options_.cooldown_s;
    }
  }

  const auto find_target = [&]() -> const TrackedPerson* {
    return target_ ? Find(in.people, target_->person_id) : nullptr;
  };
  const auto preempts = [&]() {
    return best && target_ && best->person_id != target_->person_id && best->kind > target_->kind;
  };
  switch (state_) {
    case PolicyState::kIdle:
    case PolicyState::kGuiding:
      if (best) StartApproach(in, *best, best->reason);
      break;
    case PolicyState::kApproach:
    case PolicyState::kRespond: {
      const TrackedPerson* p = find_target();
      if (!p) p = Retarget(in);
      const bool approach = state_ == PolicyState::kApproach;
      const double elapsed = in.t_s - state_since_s_;
      if (p) {
        target_->last_p_map = p->p_map;
        target_->lost_since_s.reset();
      } else if (!target_->lost_since_s) {
        target_->lost_since_s = in.t_s;
      }
      const bool waiting = !p && approach && options_.retarget_distance_m > 0.0 &&
                           options_.retarget_grace_s > 0.0 &&
                           in.t_s - *target_->lost_since_s <= options_.retarget_grace_s;
      if (waiting) {
        // Driving on to the approach pose; a new track at the person's place
        // is taken for them (Retarget). A more urgent candidate still
        // pre-empts.
        if (preempts() && StartApproach(in, *best, best->reason)) {
          // Pre-empted by a more urgent response.
        } else if (elapsed > options_.approach_timeout_s) {
          std::ostringstream os;
          os << "approach timeout after " << elapsed << " s (limit " << options_.approach_timeout_s
             << " s), the person's track lost";
          BeginReturn(in, os.str());
        }
      } else if (!p) {
        std::ostringstream os;
        os << "person " << target_->person_id << " left";
        if (approach && options_.retarget_distance_m > 0.0) {
          os << " (no standing track within " << options_.retarget_distance_m
             << " m of its last position " << Fmt(target_->last_p_map) << " for "
             << in.t_s - *target_->lost_since_s << " s)";
        }
        BeginReturn(in, os.str());
      } else if (target_->kind == ResponseKind::kAskToMove && !Obstructing(*p)) {
        BeginReturn(in, "person " + std::to_string(p->id) + " no longer obstructs the tour path");
      } else if (preempts() && StartApproach(in, *best, best->reason)) {
        // Pre-empted by a more urgent response.
      } else if (approach && elapsed > options_.approach_timeout_s) {
        std::ostringstream os;
        os << "approach timeout after " << elapsed << " s (limit " << options_.approach_timeout_s
           << " s)";
        BeginReturn(in, os.str());
      } else if (!approach && elapsed > options_.respond_duration_s) {
        std::ostringstream os;
        os << "respond duration elapsed after " << elapsed << " s (limit "
           << options_.respond_duration_s << " s)";
        BeginReturn(in, os.str());
      } else if (approach &&
                 (p->p_map - target_->planned_p_map).norm() > options_.replan_distance_m) {
        const ApproachSummary a =
            geometry_.ApproachPose(*p, in.T_map_robot, in.people, tour_path_m_);
        Candidate c;
        c.kind = target_->kind;
        c.person_id = p->id;
        c.cell = target_->cell;
        c.normality_score = target_->normality_score;
        if (a.pose && TryGoTo(in, *a.pose, "approach")) {
          target_->planned_p_map = p->p_map;
        } else {
          Refuse(in.t_s,
                 c,
                 "person " + std::to_string(p->id) + " moved to " + Fmt(p->p_map) +
                     "; no safe approach pose: " + (a.pose ? "pose collides" : a.message));
          retry_after_[p->id] = in.t_s + options_.refusal_retry_s;
          BeginReturn(in, "no safe approach pose after the person moved");
        }
      } else if (approach && Arrived(in) && !p->seen_by_camera) {
        // At the approach pose, facing the track: speak only once the
        // camera sees someone there.
        if (!arrived_unseen_since_) arrived_unseen_since_ = in.t_s;
        if (in.t_s - *arrived_unseen_since_ > options_.confirm_timeout_s) {
          Candidate c;
          c.kind = target_->kind;
          c.person_id = p->id;
          c.cell = target_->cell;
          c.normality_score = target_->normality_score;
          std::ostringstream os;
          os << "arrived, but the camera has not seen a person at track " << p->id << " within "
             << options_.confirm_timeout_s << " s (a laser-only track)";
          Refuse(in.t_s, c, os.str());
          retry_after_[p->id] = in.t_s + options_.cooldown_s;
          BeginReturn(in, "nobody seen at track " + std::to_string(p->id));
        }
      } else if (approach && Arrived(in)) {
        Transition(in.t_s,
                   PolicyState::kRespond,
                   "arrived at " + Fmt(*goal_) + ", " +
                       std::to_string((p->p_map - in.T_map_robot.translation()).norm()) +
                       " m from the person");
        Command say;
        say.kind = CommandKind::kSay;
        say.t_s = in.t_s;
        say.text = target_->kind == ResponseKind::kAskToMove ? options_.ask_to_move_text
                                                             : options_.offer_help_text;
        say.person_id = p->id;
        say.response = target_->kind;
        Issue(std::move(say));
      }
      break;
    }
    case PolicyState::kReturn: {
      const double elapsed = in.t_s - state_since_s_;
      if (best && StartApproach(in, *best, best->reason)) {
        // Pre-empted the return.
      } else if (goal_pending_ && TryGoTo(in, return_pose_, "return")) {
        // The return pose is free again.
      } else if (Arrived(in) || elapsed > options_.return_timeout_s) {
        std::ostringstream os;
        if (Arrived(in)) {
          os << "returned to " << Fmt(return_pose_);
        } else {
          os << "return timeout after " << elapsed << " s (limit " << options_.return_timeout_s
             << " s)";
        }
        const PolicyState base = resume_tour_ ? PolicyState::kGuiding : BaseState(in.touring);
        Transition(in.t_s, base, os.str());
        goal_.reset();
        goal_pending_ = false;
        if (resume_tour_) {
          Command resume;
          resume.kind = CommandKind::kResumeTour;
          resume.t_s = in.t_s;
          Issue(std::move(resume));
        }
        resume_tour_ = false;
      }
      break;
    }
  }

  summary.state = state_;
  summary.target_person = this->target_person();
  return summary;
}

}  // namespace bcm::policy
