// The decision policy in a few lines: a room, a tour path, a visitor
// standing on it; the robot is told to stop, approach, speak and go back.
// Run: build/bin/policy_example (prints the commands and the decision log).
#include <cstdio>

#include "bcm/policy/policy.h"

int main() {
  using namespace bcm::policy;
  ObstacleMap room(160, 120, 0.05, {0.0, 0.0});   // 8 m x 6 m, 5 cm cells
  room.MarkBox({0.0, 0.0}, {8.0, 0.1});           // the south wall
  Policy policy(room, {{1.0, 3.0}, {7.0, 3.0}});  // the tour path
  TrackedPerson visitor;
  visitor.id = 7;
  visitor.p_map = {4.0, 3.0};  // on the path
  PolicyInput in;
  in.T_map_robot = bcm::estimation::Pose2(1.5, 3.0, 0.0);
  in.people = {visitor};
  in.events = {{7, {{13, 10}, 0.0, 3.2}}};  // a response event in the visitor's cell
  (void)policy.Tick(in);                    // -> Approach: Stop, GoTo
  in.t_s = 4.0;
  in.T_map_robot = *policy.goal();  // the robot arrived
  in.events.clear();
  (void)policy.Tick(in);  // -> Respond: Say
  in.t_s = 9.0;
  in.people[0].p_map = {4.0, 5.0};  // the visitor stepped aside
  (void)policy.Tick(in);            // -> Return: GoTo the tour
  for (const Command& c : policy.TakeCommands()) std::printf("%s\n", c.BriefReport().c_str());
  for (const LogEntry& e : policy.log()) std::printf("%s\n", e.ToString().c_str());
  return 0;
}
