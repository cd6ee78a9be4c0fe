// A short simulated log in memory, for tests that link bcm::simulation: a
// scenario as it is, or the builtin exhibition for `duration_s` with its
// visitors (arrivals at `arrival_rate_per_min`, or the scenario's rate when
// negative) or with nobody (people false); with the true robot poses.
#ifndef BCM_TESTS_TESTING_SIMULATED_LOG_H_
#define BCM_TESTS_TESTING_SIMULATED_LOG_H_

#include <map>
#include <string>
#include <variant>
#include <vector>

#include "bcm/estimation/log/log.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

namespace bcm::testing {

struct SimulatedLog {
  estimation::LogHeader header;
  std::vector<estimation::LogRecord> records;  // ground truth included
  std::map<double, estimation::Pose2> truth;   // the robot's true poses by time
  simulation::World world;
  estimation::Pose2 start;  // the robot's pose at the first scan
};

// `scenario` as it is, for its duration.
inline SimulatedLog SimulateScenario(const simulation::Scenario& scenario,
                                     int seed,
                                     const std::string& source) {
  simulation::Simulator sim({}, scenario, seed);
  SimulatedLog log;
  log.header = sim.Header(source);
  log.world = scenario.world;
  log.start = scenario.robot.start.value_or(scenario.world.robot_post);
  sim.Run([&](const estimation::LogRecord& r) {
    log.records.push_back(r);
    if (const auto* g = std::get_if<estimation::GroundTruthRecord>(&r))
      log.truth[g->t] = g->T_map_base;
  });
  return log;
}

inline SimulatedLog SimulateExhibition(double duration_s,
                                       bool people,
                                       int seed,
                                       const std::string& source,
                                       double arrival_rate_per_min = -1.0) {
  simulation::Scenario scenario = simulation::BuiltinExhibitionScenario();
  scenario.duration_s = duration_s;
  if (!people) {
    scenario.arrivals.rate_per_min = 0.0;
    scenario.scripted.clear();
    scenario.replays.clear();
  } else if (arrival_rate_per_min >= 0) {
    scenario.arrivals.rate_per_min = arrival_rate_per_min;
  }
  return SimulateScenario(scenario, seed, source);
}

}  // namespace bcm::testing

#endif  // BCM_TESTS_TESTING_SIMULATED_LOG_H_
