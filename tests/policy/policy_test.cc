#include "bcm/policy/policy.h"

#include <cmath>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "room.h"

namespace bcm::policy {
namespace {

using estimation::Pose2;
using testing::Person;
using testing::Room;

const std::vector<Eigen::Vector2d> kPath = {{1.0, 3.0}, {7.0, 3.0}};
const Pose2 kStart(1.5, 3.0, 0.0);

PersonJudgement Abnormal(int id, double score = 0.1) {
  PersonJudgement j;
  j.person_id = id;
  j.cell = {13, 10};
  j.normality.score = score;
  j.normality.decision = cognition::Decision::kAbnormal;
  return j;
}

PersonJudgement Normal(int id) {
  PersonJudgement j = Abnormal(id, 0.9);
  j.normality.decision = cognition::Decision::kNormal;
  return j;
}

PersonEvent Event(int id, double t_s, double value = 3.2) {
  PersonEvent e;
  e.person_id = id;
  e.event.cell = {13, 10};
  e.event.t_s = t_s;
  e.event.value = value;
  return e;
}

PolicyInput Input(double t_s,
                  const Pose2& robot,
                  std::vector<TrackedPerson> people,
                  std::vector<PersonJudgement> judgements = {},
                  std::vector<PersonEvent> events = {}) {
  PolicyInput in;
  in.t_s = t_s;
  in.T_map_robot = robot;
  in.touring = true;
  in.people = std::move(people);
  in.judgements = std::move(judgements);
  in.events = std::move(events);
  return in;
}

// Ticks, checks that every GoTo is collision-free with the tick's people.
std::vector<Command> Step(Policy& policy, const PolicyInput& in) {
  (void)policy.Tick(in);
  std::vector<Command> out = policy.TakeCommands();
  for (const auto& c : out) {
    if (c.kind == CommandKind::kGoTo) {
      EXPECT_TRUE(policy.geometry().PoseFree(c.goal, in.people)) << c.BriefReport();
    }
  }
  return out;
}

std::vector<CommandKind> Kinds(const std::vector<Command>& commands) {
  std::vector<CommandKind> out;
  for (const auto& c : commands) out.push_back(c.kind);
  return out;
}

TEST(Policy, OptionsDefaultsValidAndBadFieldsRejected) {
  Policy::Options o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  const auto rejects = [&](auto mutate, const char* field) {
    Policy::Options bad;
    mutate(bad);
    std::string w;
    EXPECT_FALSE(bad.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
    EXPECT_THROW(Policy(Room(), kPath, bad), std::invalid_argument);
  };
  rejects([](auto& b) { b.approach_timeout_s = 0.0; }, "approach_timeout_s");
  rejects([](auto& b) { b.respond_duration_s = NAN; }, "respond_duration_s");
  rejects([](auto& b) { b.return_timeout_s = -1.0; }, "return_timeout_s");
  rejects([](auto& b) { b.cooldown_s = -1.0; }, "cooldown_s");
  rejects([](auto& b) { b.refusal_retry_s = 0.0; }, "refusal_retry_s");
  rejects([](auto& b) { b.arrive_tolerance_m = 0.0; }, "arrive_tolerance_m");
  rejects([](auto& b) { b.arrive_tolerance_rad = 4.0; }, "arrive_tolerance_rad");
  rejects([](auto& b) { b.replan_distance_m = INFINITY; }, "replan_distance_m");
  rejects([](auto& b) { b.still_speed_mps = -0.1; }, "still_speed_mps");
  rejects([](auto& b) { b.obstruction_dwell_s = -1.0; }, "obstruction_dwell_s");
  rejects([](auto& b) { b.confirm_timeout_s = 0.0; }, "confirm_timeout_s");
  rejects([](auto& b) { b.retarget_distance_m = -0.1; }, "retarget_distance_m");
  rejects([](auto& b) { b.retarget_grace_s = NAN; }, "retarget_grace_s");
  rejects([](auto& b) { b.ask_to_move_text.clear(); }, "ask_to_move_text");
  rejects([](auto& b) { b.geometry.clearance_m = -1.0; }, "geometry: PolicyGeometry::Options");
  EXPECT_THROW(Policy(Room(), {{1.0, 1.0}}), InputError);
  EXPECT_THROW(Policy(Room(), {{1.0, 1.0}, {NAN, 1.0}}), InputError);
}

TEST(Policy, NamesRoundTrip) {
  for (PolicyState s : {PolicyState::kIdle,
                        PolicyState::kGuiding,
                        PolicyState::kApproach,
                        PolicyState::kRespond,
                        PolicyState::kReturn}) {
    EXPECT_EQ(PolicyStateFromString(ToString(s)), s);
  }
  for (ResponseKind k : {ResponseKind::kNone,
                         ResponseKind::kWarn,
                         ResponseKind::kOfferHelp,
                         ResponseKind::kAskToMove}) {
    EXPECT_EQ(ResponseKindFromString(ToString(k)), k);
  }
  EXPECT_THROW(PolicyStateFromString("dancing"), InputError);
  EXPECT_THROW(ResponseKindFromString("shout"), InputError);
}

TEST(Policy, WholeCycleObstructionApproachRespondReturnGuiding) {
  Policy policy(Room(), kPath);  // dwell 2 s, cool-down 60 s
  const TrackedPerson on_path = Person(7, 4.0, 3.0);
  std::vector<Command> c = Step(policy, Input(0.0, kStart, {on_path}, {Abnormal(7)}));
  EXPECT_EQ(policy.state(), PolicyState::kGuiding);
  EXPECT_TRUE(c.empty());
  c = Step(policy, Input(1.0, kStart, {on_path}, {Abnormal(7)}));
  EXPECT_EQ(policy.state(), PolicyState::kGuiding);  // not yet 2 s
  EXPECT_TRUE(c.empty());

  c = Step(policy, Input(2.0, kStart, {on_path}, {Abnormal(7)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  EXPECT_EQ(policy.target_person(), 7);
  EXPECT_EQ(policy.target_response(), ResponseKind::kAskToMove);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kStop, CommandKind::kGoTo}));
  const Pose2 goal = c[1].goal;
  EXPECT_NEAR((goal.translation() - on_path.p_map).norm(), 1.2, 1e-9);
  ASSERT_GE(c[1].path_m.size(), 2u);
  EXPECT_EQ(c[1].path_m.front(), kStart.translation());
  EXPECT_EQ(c[1].path_m.back(), goal.translation());
  for (std::size_t i = 1; i < c[1].path_m.size(); ++i) {
    EXPECT_TRUE(policy.geometry().SegmentFree(c[1].path_m[i - 1], c[1].path_m[i], {on_path}));
  }
  EXPECT_NEAR(goal.x(), 2.8, 1e-9);      // on the robot's side
  EXPECT_NEAR(goal.theta(), 0.0, 1e-9);  // facing the person
  const LogEntry& start = policy.log().back();
  EXPECT_EQ(start.from, PolicyState::kGuiding);
  EXPECT_EQ(start.to, PolicyState::kApproach);
  EXPECT_EQ(start.person_id, 7);
  ASSERT_TRUE(start.cell);
  EXPECT_EQ(*start.cell, (cognition::CellIndex{13, 10}));
  ASSERT_TRUE(start.normality_score);
  EXPECT_DOUBLE_EQ(*start.normality_score, 0.1);
  EXPECT_NE(start.reason.find("tour path"), std::string::npos) << start.ToString();

  c = Step(policy, Input(2.5, kStart, {on_path}, {Abnormal(7)}));
  EXPECT_EQ(policy.state(), PolicyState::kApproach);  // not there yet
  EXPECT_TRUE(c.empty());

  c = Step(policy, Input(3.0, goal, {on_path}, {Abnormal(7)}));
  ASSERT_EQ(policy.state(), PolicyState::kRespond);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kSay}));
  EXPECT_EQ(c[0].text, policy.options().ask_to_move_text);
  EXPECT_EQ(c[0].person_id, 7);

  c = Step(policy, Input(4.0, goal, {on_path}, {Abnormal(7)}));
  EXPECT_EQ(policy.state(), PolicyState::kRespond);
  EXPECT_TRUE(c.empty());

  // The person steps aside: the robot goes back to where it left the tour.
  c = Step(policy, Input(5.0, goal, {Person(7, 4.0, 5.0)}, {Normal(7)}));
  ASSERT_EQ(policy.state(), PolicyState::kReturn);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
  EXPECT_EQ(c[0].goal, kStart);
  EXPECT_NE(policy.log().back().reason.find("no longer obstructs"), std::string::npos);
  EXPECT_DOUBLE_EQ(*policy.CooldownUntil(7), 65.0);

  c = Step(policy, Input(6.0, kStart, {Person(7, 4.0, 5.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kGuiding);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kResumeTour}));
  EXPECT_FALSE(policy.target_person());

  // Back on the path within the cool-down: no repeat.
  for (double t = 7.0; t <= 64.5; t += 0.5) {
    c = Step(policy, Input(t, kStart, {on_path}, {Abnormal(7)}));
    ASSERT_EQ(policy.state(), PolicyState::kGuiding) << t;
    ASSERT_TRUE(c.empty()) << t;
  }
  // After it: responded to again.
  c = Step(policy, Input(65.0, kStart, {on_path}, {Abnormal(7)}));
  EXPECT_EQ(policy.state(), PolicyState::kApproach);

  std::vector<std::pair<PolicyState, PolicyState>> transitions;
  for (const auto& e : policy.log()) {
    if (e.kind == LogKind::kTransition) transitions.emplace_back(e.from, e.to);
  }
  const std::vector<std::pair<PolicyState, PolicyState>> expected = {
      {PolicyState::kIdle, PolicyState::kGuiding},
      {PolicyState::kGuiding, PolicyState::kApproach},
      {PolicyState::kApproach, PolicyState::kRespond},
      {PolicyState::kRespond, PolicyState::kReturn},
      {PolicyState::kReturn, PolicyState::kGuiding},
      {PolicyState::kGuiding, PolicyState::kApproach}};
  EXPECT_EQ(transitions, expected);
}

TEST(Policy, APassingOrNormalPersonOnThePathGetsNoResponse) {
  Policy policy(Room(), kPath);
  TrackedPerson walking = Person(1, 4.0, 3.0);
  walking.v_map_mps = {0.0, 1.0};
  for (double t = 0.0; t < 10.0; t += 0.5) {
    const auto c =
        Step(policy, Input(t, kStart, {walking, Person(2, 5.0, 3.0)}, {Abnormal(1), Normal(2)}));
    ASSERT_TRUE(c.empty()) << t;
  }
  EXPECT_EQ(policy.state(), PolicyState::kGuiding);
}

TEST(Policy, AMoreUrgentEventPreemptsAndALessUrgentOneDoesNot) {
  Policy policy(Room(), kPath);
  TrackedPerson picking = Person(1, 4.0, 5.0);  // off the path
  picking.body_probabilities = {0.1, 0.0, 0.9};
  auto c = Step(policy, Input(0.0, kStart, {picking}, {Abnormal(1)}, {Event(1, 0.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  EXPECT_EQ(policy.target_response(), ResponseKind::kOfferHelp);
  EXPECT_EQ(policy.target_person(), 1);

  const TrackedPerson blocking = Person(2, 4.5, 3.0);
  c = Step(policy, Input(1.0, kStart, {picking, blocking}, {}, {Event(2, 1.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  EXPECT_EQ(policy.target_person(), 2);
  EXPECT_EQ(policy.target_response(), ResponseKind::kAskToMove);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
  EXPECT_NEAR((c[0].goal.translation() - blocking.p_map).norm(), 1.2, 1e-9);
  const LogEntry& e = policy.log().back();
  EXPECT_EQ(e.from, PolicyState::kApproach);
  EXPECT_EQ(e.to, PolicyState::kApproach);
  EXPECT_NE(e.reason.find("pre-empts offer_help for person 1"), std::string::npos) << e.ToString();

  // Another offer-help event does not pre-empt the ask-to-move (below). And
  // while an offer-help approach waits for its lost target's track (the
  // retarget grace), an ask-to-move still pre-empts it.
  {
    Policy waiting(Room(), kPath);
    (void)Step(waiting, Input(0.0, kStart, {picking}, {Abnormal(1)}, {Event(1, 0.0)}));
    ASSERT_EQ(waiting.target_response(), ResponseKind::kOfferHelp);
    (void)Step(waiting, Input(1.0, kStart, {}));  // the track is gone
    ASSERT_EQ(waiting.state(), PolicyState::kApproach);
    const auto w = Step(waiting, Input(2.0, kStart, {blocking}, {}, {Event(2, 2.0)}));
    EXPECT_EQ(waiting.state(), PolicyState::kApproach);
    EXPECT_EQ(waiting.target_person(), 2);
    EXPECT_EQ(waiting.target_response(), ResponseKind::kAskToMove);
    EXPECT_EQ(Kinds(w), (std::vector<CommandKind>{CommandKind::kGoTo}));
  }
  TrackedPerson sitting = Person(3, 6.0, 5.0);
  sitting.body_probabilities = {0.0, 1.0, 0.0};
  c = Step(policy, Input(2.0, kStart, {picking, blocking, sitting}, {}, {Event(3, 2.0)}));
  EXPECT_EQ(policy.target_person(), 2);
  EXPECT_TRUE(c.empty());
}

TEST(Policy, TimeoutsFire) {
  Policy::Options o;
  Policy policy(Room(), kPath, o);
  const TrackedPerson p = Person(7, 4.0, 3.0);
  (void)Step(policy, Input(0.0, kStart, {p}, {}, {Event(7, 0.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  // The robot never gets there.
  (void)Step(policy, Input(30.0, kStart, {p}));
  EXPECT_EQ(policy.state(), PolicyState::kApproach);
  auto c = Step(policy, Input(30.5, kStart, {p}));
  ASSERT_EQ(policy.state(), PolicyState::kReturn);
  EXPECT_NE(policy.log().back().reason.find("approach timeout"), std::string::npos);
  c = Step(policy, Input(31.0, kStart, {p}));
  EXPECT_EQ(policy.state(), PolicyState::kGuiding);
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kResumeTour}));

  // Respond duration: a person who never moves.
  Policy second(Room(), kPath, o);
  c = Step(second, Input(0.0, kStart, {p}, {}, {Event(7, 0.0)}));
  const Pose2 goal = c.back().goal;
  (void)Step(second, Input(1.0, goal, {p}));
  ASSERT_EQ(second.state(), PolicyState::kRespond);
  (void)Step(second, Input(21.0, goal, {p}));
  EXPECT_EQ(second.state(), PolicyState::kRespond);
  c = Step(second, Input(21.5, goal, {p}));
  ASSERT_EQ(second.state(), PolicyState::kReturn);
  EXPECT_NE(second.log().back().reason.find("respond duration"), std::string::npos);
  // Return timeout: the robot never gets back; the tour resumes anyway.
  (void)Step(second, Input(61.5, goal, {p}));
  EXPECT_EQ(second.state(), PolicyState::kReturn);
  c = Step(second, Input(62.0, goal, {p}));
  EXPECT_EQ(second.state(), PolicyState::kGuiding);
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kResumeTour}));
  EXPECT_NE(second.log().back().reason.find("return timeout"), std::string::npos);
}

TEST(Policy, TargetLeavingEndsTheApproach) {
  Policy policy(Room(), kPath);  // retarget grace 5 s
  (void)Step(policy, Input(0.0, kStart, {Person(7, 4.0, 3.0)}, {}, {Event(7, 0.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  // The track gone: the robot drives on, waiting for a track at its place.
  auto c = Step(policy, Input(1.0, kStart, {}));
  EXPECT_EQ(policy.state(), PolicyState::kApproach);
  EXPECT_TRUE(c.empty());
  c = Step(policy, Input(6.0, kStart, {Person(8, 5.0, 3.0)}));  // 1 m away: someone else
  EXPECT_EQ(policy.state(), PolicyState::kApproach);
  c = Step(policy, Input(6.5, kStart, {}));
  EXPECT_EQ(policy.state(), PolicyState::kReturn);
  EXPECT_NE(policy.log().back().reason.find("person 7 left (no standing track within 0.7 m"),
            std::string::npos)
      << policy.log().back().reason;
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
  // Without the grace it returns at once.
  Policy::Options o;
  o.retarget_grace_s = 0.0;
  Policy quick(Room(), kPath, o);
  (void)Step(quick, Input(0.0, kStart, {Person(7, 4.0, 3.0)}, {}, {Event(7, 0.0)}));
  ASSERT_EQ(quick.state(), PolicyState::kApproach);
  c = Step(quick, Input(1.0, kStart, {}));
  EXPECT_EQ(quick.state(), PolicyState::kReturn);
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
}

// The tracker may end the target's track and start a new one on the same
// person: the approach goes on with the new track (logged), instead of a
// return and a new approach; a walker there is not taken for it.
TEST(Policy, AReBornTrackOfTheTargetContinuesTheApproach) {
  for (const double retarget_m : {0.7, 0.0}) {
    Policy::Options o;
    o.retarget_distance_m = retarget_m;
    Policy policy(Room(), kPath, o);
    const TrackedPerson first = Person(7, 4.0, 3.0);
    for (double t : {0.0, 1.0, 2.0}) (void)Step(policy, Input(t, kStart, {first}, {Abnormal(7)}));
    ASSERT_EQ(policy.state(), PolicyState::kApproach);
    ASSERT_TRUE(policy.goal());
    const Pose2 goal = *policy.goal();
    TrackedPerson walker = Person(11, 4.1, 3.0);
    walker.v_map_mps = {1.0, 0.0};
    const TrackedPerson reborn = Person(9, 4.2, 3.1);
    // One tick with no track there (the tracker confirms the new one later).
    auto c = Step(policy, Input(3.0, kStart, {walker}));
    if (retarget_m == 0.0) {
      EXPECT_EQ(policy.state(), PolicyState::kReturn);
      EXPECT_NE(policy.log().back().reason.find("person 7 left"), std::string::npos);
      continue;
    }
    EXPECT_EQ(policy.state(), PolicyState::kApproach);
    const std::size_t log_size = policy.log().size();
    c = Step(policy, Input(4.0, kStart, {walker, reborn}));
    EXPECT_EQ(policy.state(), PolicyState::kApproach);
    EXPECT_EQ(policy.target_person(), 9);
    EXPECT_TRUE(c.empty());  // the same approach pose (moved < replan_distance_m)
    ASSERT_EQ(policy.log().size(), log_size + 1);
    const LogEntry& e = policy.log().back();
    EXPECT_EQ(e.kind, LogKind::kRetarget);
    EXPECT_EQ(e.person_id, 9);
    EXPECT_NE(e.reason.find("track 7 ended; track 9"), std::string::npos) << e.reason;
    EXPECT_EQ(ToString(e.kind), "retarget");
    // Arrived: it speaks to the new track.
    TrackedPerson seen = reborn;
    seen.seen_by_camera = true;
    c = Step(policy, Input(5.0, goal, {walker, seen}));
    EXPECT_EQ(policy.state(), PolicyState::kRespond);
    ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kSay}));
    EXPECT_EQ(c[0].person_id, 9);
  }
}

TEST(Policy, OfferHelpCycleAndReplanWhenThePersonMoves) {
  Policy policy(Room(), kPath);
  TrackedPerson picking = Person(1, 4.0, 5.0);  // off the path, picking up
  picking.body_probabilities = {0.2, 0.0, 0.8};
  auto c = Step(policy, Input(0.0, kStart, {picking}, {Abnormal(1)}, {Event(1, 0.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  ASSERT_EQ(c.back().kind, CommandKind::kGoTo);
  const Pose2 first = c.back().goal;
  // Small moves keep the goal; a move beyond replan_distance_m gets a new one.
  picking.p_map = {4.3, 5.0};
  c = Step(policy, Input(1.0, kStart, {picking}));
  EXPECT_TRUE(c.empty());
  picking.p_map = {5.0, 4.6};
  c = Step(policy, Input(2.0, kStart, {picking}));
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
  EXPECT_NE(c[0].goal, first);
  EXPECT_NEAR((c[0].goal.translation() - picking.p_map).norm(), 1.2, 1e-9);
  const Pose2 goal = c[0].goal;
  c = Step(policy, Input(3.0, goal, {picking}));
  ASSERT_EQ(policy.state(), PolicyState::kRespond);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kSay}));
  EXPECT_EQ(c[0].text, policy.options().offer_help_text);
  EXPECT_EQ(c[0].response, ResponseKind::kOfferHelp);
  // Off the path, an offer of help ends when the person leaves.
  c = Step(policy, Input(8.0, goal, {}));
  EXPECT_EQ(policy.state(), PolicyState::kReturn);
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
}

TEST(Policy, NoSafeApproachPoseIsALoggedRefusal) {
  ObstacleMap map = Room();
  map.MarkBox({3.8, 2.8}, {4.2, 3.2});  // a pillar on the path, the "person" inside it
  Policy policy(map, kPath);
  const TrackedPerson ghost = Person(7, 4.0, 3.0);
  auto c = Step(policy, Input(0.0, kStart, {ghost}, {}, {Event(7, 0.0)}));
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(policy.state(), PolicyState::kGuiding);
  ASSERT_FALSE(policy.log().empty());
  EXPECT_EQ(policy.log().back().kind, LogKind::kRefusal);
  EXPECT_EQ(policy.log().back().person_id, 7);
  EXPECT_NE(policy.log().back().reason.find("inside a static obstacle"), std::string::npos)
      << policy.log().back().ToString();
  const auto refusals = [&]() {
    int n = 0;
    for (const auto& e : policy.log()) n += e.kind == LogKind::kRefusal;
    return n;
  };
  c = Step(policy, Input(1.0, kStart, {ghost}, {}, {Event(7, 1.0)}));
  EXPECT_EQ(refusals(), 1);  // retried only after refusal_retry_s
  c = Step(policy, Input(5.0, kStart, {ghost}, {}, {Event(7, 5.0)}));
  EXPECT_EQ(refusals(), 2);
  EXPECT_TRUE(c.empty());
}

TEST(Policy, AnOccupiedReturnPoseIsNeverCommanded) {
  Policy policy(Room(), kPath);
  const TrackedPerson p = Person(7, 4.0, 3.0);
  auto c = Step(policy, Input(0.0, kStart, {p}, {}, {Event(7, 0.0)}));
  const Pose2 goal = c.back().goal;
  (void)Step(policy, Input(1.0, goal, {p}));
  ASSERT_EQ(policy.state(), PolicyState::kRespond);
  // The person leaves, another stands where the robot left the tour.
  const TrackedPerson squatter = Person(8, 1.6, 3.0);
  c = Step(policy, Input(2.0, goal, {squatter}));
  ASSERT_EQ(policy.state(), PolicyState::kReturn);
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kStop}));
  EXPECT_EQ(policy.log().back().kind, LogKind::kRefusal);
  c = Step(policy, Input(3.0, goal, {squatter}));
  EXPECT_TRUE(c.empty());
  c = Step(policy, Input(4.0, goal, {}));
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
  EXPECT_EQ(c[0].goal, kStart);
}

TEST(Policy, WarnSaysSomethingWithoutLeavingTheTour) {
  Policy policy(Room(), kPath);
  const TrackedPerson standing = Person(3, 4.0, 5.0);  // off the path, standing
  auto c = Step(policy, Input(0.0, kStart, {standing}, {Abnormal(3)}, {Event(3, 0.0)}));
  EXPECT_EQ(policy.state(), PolicyState::kGuiding);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kSay}));
  EXPECT_EQ(c[0].text, policy.options().warn_text);
  EXPECT_EQ(c[0].response, ResponseKind::kWarn);
  EXPECT_EQ(policy.log().back().kind, LogKind::kWarn);
  c = Step(policy, Input(1.0, kStart, {standing}, {Abnormal(3)}, {Event(3, 1.0)}));
  EXPECT_TRUE(c.empty());  // cool-down
}

// A laser-only track (no skeleton ever associated): approached, but not
// spoken to until the camera sees someone there; if nobody is seen within
// confirm_timeout_s the robot gives up (a refusal) and returns. Warnings,
// spoken without an approach, go only to people the camera has seen.
TEST(Policy, ALaserOnlyTrackIsApproachedButNotSpokenTo) {
  Policy policy(Room(), kPath);  // confirm_timeout_s 5
  TrackedPerson ghost = Person(7, 4.0, 3.0);
  ghost.seen_by_camera = false;
  (void)Step(policy, Input(0.0, kStart, {ghost}, {Abnormal(7)}));
  auto c = Step(policy, Input(2.0, kStart, {ghost}, {Abnormal(7)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kStop, CommandKind::kGoTo}));
  const Pose2 goal = c[1].goal;
  for (double t = 3.0; t <= 8.0; t += 1.0) {
    c = Step(policy, Input(t, goal, {ghost}, {Abnormal(7)}));
    EXPECT_EQ(policy.state(), PolicyState::kApproach) << t;
    EXPECT_TRUE(c.empty()) << t;  // no Say
  }
  c = Step(policy, Input(8.5, goal, {ghost}, {Abnormal(7)}));
  EXPECT_EQ(policy.state(), PolicyState::kReturn);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));
  bool refused = false;
  for (const auto& e : policy.log()) {
    refused |= e.kind == LogKind::kRefusal &&
               e.reason.find("camera has not seen a person at track 7") != std::string::npos;
  }
  EXPECT_TRUE(refused);

  // Seen while waiting at the approach pose: spoken to then.
  Policy second(Room(), kPath);
  (void)Step(second, Input(0.0, kStart, {ghost}, {Abnormal(7)}));
  c = Step(second, Input(2.0, kStart, {ghost}, {Abnormal(7)}));
  const Pose2 goal2 = c[1].goal;
  c = Step(second, Input(3.0, goal2, {ghost}, {Abnormal(7)}));
  EXPECT_TRUE(c.empty());
  TrackedPerson seen = ghost;
  seen.seen_by_camera = true;
  c = Step(second, Input(4.0, goal2, {seen}, {Abnormal(7)}));
  EXPECT_EQ(second.state(), PolicyState::kRespond);
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kSay}));
  EXPECT_EQ(c[0].person_id, 7);

  // No warning to a laser-only track; the same track seen: warned.
  Policy third(Room(), kPath);
  TrackedPerson standing = Person(3, 4.0, 5.0);
  standing.seen_by_camera = false;
  c = Step(third, Input(0.0, kStart, {standing}, {Abnormal(3)}, {Event(3, 0.0)}));
  EXPECT_TRUE(c.empty());
  standing.seen_by_camera = true;
  c = Step(third, Input(1.0, kStart, {standing}, {Abnormal(3)}, {Event(3, 1.0)}));
  ASSERT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kSay}));
  EXPECT_EQ(c[0].response, ResponseKind::kWarn);
}

TEST(Policy, CallbackSeesTheQueuedCommands) {
  Policy policy(Room(), kPath);
  std::vector<Command> seen;
  policy.SetCommandCallback([&](const Command& c) { seen.push_back(c); });
  const TickSummary s = policy.Tick(Input(0.0, kStart, {Person(7, 4.0, 3.0)}, {}, {Event(7, 0.0)}));
  EXPECT_EQ(s.commands, 2u);
  EXPECT_EQ(s.state, PolicyState::kApproach);
  EXPECT_EQ(s.target_person, 7);
  EXPECT_NE(s.BriefReport().find("approach"), std::string::npos);
  const auto queued = policy.TakeCommands();
  ASSERT_EQ(seen.size(), queued.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].kind, queued[i].kind);
    EXPECT_EQ(seen[i].goal, queued[i].goal);
  }
  EXPECT_TRUE(policy.TakeCommands().empty());
}

TEST(Policy, BadInputIsRejectedWithTheStateUnchanged) {
  Policy policy(Room(), kPath);
  const TrackedPerson p = Person(7, 4.0, 3.0);
  (void)Step(policy, Input(1.0, kStart, {p}, {}, {Event(7, 1.0)}));
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  const std::size_t log_size = policy.log().size();
  const Pose2 goal = *policy.goal();
  const auto rejected = [&](const PolicyInput& in, const char* needle) {
    try {
      (void)policy.Tick(in);
      ADD_FAILURE() << "no throw for " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_EQ(policy.state(), PolicyState::kApproach);
    EXPECT_EQ(policy.log().size(), log_size);
    EXPECT_TRUE(policy.TakeCommands().empty());
    EXPECT_EQ(*policy.goal(), goal);
    EXPECT_EQ(policy.target_person(), 7);
  };
  rejected(Input(2.0, kStart, {p}, {}, {Event(9, 2.0)}), "not among");
  rejected(Input(2.0, kStart, {p}, {Abnormal(9)}), "not among");
  rejected(Input(2.0, kStart, {p}, {Normal(7)}, {Event(7, 2.0)}), "conflicting");
  rejected(Input(2.0, kStart, {p}, {}, {Event(7, 2.0), Event(7, 2.0, 4.0)}), "conflicting");
  rejected(Input(2.0, kStart, {p}, {Abnormal(7), Abnormal(7)}), "conflicting");
  rejected(Input(2.0, kStart, {p}, {}, {Event(7, 3.0)}), "event time");
  rejected(Input(2.0, Pose2(NAN, 3.0, 0.0), {p}), "T_map_robot");
  rejected(Input(0.5, kStart, {p}), "backwards");
  rejected(Input(NAN, kStart, {p}), "t_s");
  rejected(Input(2.0, kStart, {p, p}), "twice");
  rejected(Input(2.0, kStart, {p}, {Abnormal(7, 1.5)}), "score");
  TrackedPerson bad = p;
  bad.v_map_mps.x() = NAN;
  rejected(Input(2.0, kStart, {bad}), "v_map_mps");
  // The policy goes on as if nothing happened: arriving starts Respond.
  (void)Step(policy, Input(2.0, goal, {p}));
  EXPECT_EQ(policy.state(), PolicyState::kRespond);
}

TEST(Policy, IdleWhenNotTouringAndNoResumeAfterwards) {
  Policy policy(Room(), kPath);
  PolicyInput in = Input(0.0, kStart, {Person(7, 4.0, 3.0)}, {}, {Event(7, 0.0)});
  in.touring = false;
  auto c = Step(policy, in);
  ASSERT_EQ(policy.state(), PolicyState::kApproach);
  EXPECT_EQ(Kinds(c), (std::vector<CommandKind>{CommandKind::kGoTo}));  // no Stop: not moving
  const Pose2 goal = c.back().goal;
  in = Input(1.0, goal, {Person(7, 4.0, 3.0)});
  in.touring = false;
  (void)Step(policy, in);
  in = Input(2.0, goal, {});
  in.touring = false;
  (void)Step(policy, in);
  ASSERT_EQ(policy.state(), PolicyState::kReturn);
  in = Input(3.0, kStart, {});
  in.touring = false;
  c = Step(policy, in);
  EXPECT_EQ(policy.state(), PolicyState::kIdle);
  EXPECT_TRUE(c.empty());
}

}  // namespace
}  // namespace bcm::policy
