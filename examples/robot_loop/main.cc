// robot_loop: the pipeline as a robot's control code runs it, here fed from
// a recorded log (`bcm simulate --out DIR` writes one): odometry, scans and
// camera skeletons in, tracks with their behavior and the policy's commands
// out. Copy this file to start; put your robot's messages where the log's
// records are, and its room and tour where the exhibition's are.
//
//   bcm body train --simulated --out body.model      # stand / sit / pick up
//   robot_loop DIR/log.jsonl body.model [LEARN_SECONDS]
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <variant>

#include "bcm/core/error.h"
#include "bcm/estimation/log/log.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/pipeline/pipeline.h"

namespace {

using bcm::pipeline::Pipeline;
using bcm::pipeline::Snapshot;

// Your robot's room and tour: the builtin exhibition's (a 9 m x 9 m area,
// a loop past the exhibits, the robot's post where it starts).
Pipeline::Options RoomOptions(double learn_until_s) {
  Pipeline::Options o;
  o.map.origin_x_m = -1.0;
  o.map.origin_y_m = -1.0;
  o.map.width_m = 9.0;
  o.map.height_m = 9.0;
  o.tour_path_m = {{4.6, 1.0}, {2.3, 1.2}, {2.3, 4.9}, {4.6, 4.9}, {4.6, 1.0}};
  o.slammot.initial_pose = bcm::estimation::Pose2(4.6, 1.0, M_PI / 2);  // the map frame
  o.learn_until_s = learn_until_s;
  return o;
}

const char* Behavior(const bcm::perception::BodyProbabilities& b) {
  const char* names[] = {"stand", "sit", "pick up"};
  int best = 0;
  for (int k = 1; k < 3; ++k) best = b[k] > b[best] ? k : best;
  return names[best];
}

// One line per decision step every 10 s, one per track, one per command.
void Print(const Snapshot& s) {
  if (s.step % 10 == 0 || !s.commands.empty()) {
    std::cout << "t=" << s.t_s << (s.learning ? " learning" : " using") << ", robot at ("
              << s.T_map_robot.x() << ", " << s.T_map_robot.y() << "), " << s.tracks.size()
              << " tracks\n";
    for (const auto& tr : s.tracks) {
      std::cout << "  track " << tr.id << " at (" << tr.p_map.x() << ", " << tr.p_map.y() << ")"
                << (tr.seen_by_camera ? " seen" : "");
      if (tr.body_observed_s) std::cout << ", " << Behavior(tr.body_belief);
      if (tr.judgement)
        std::cout << ", " << ToString(tr.judgement->decision) << " (" << tr.judgement->score << ")";
      std::cout << "\n";
    }
  }
  for (const auto& c : s.commands) std::cout << "  command: " << c.BriefReport() << "\n";
}

int Run(const std::string& log_path, const std::string& model_path, double learn_s) {
  bcm::estimation::LogReader reader(log_path);
  bcm::perception::BodyModel body;
  bcm::perception::LoadBodyModel(model_path, &body);
  std::optional<Pipeline> pipeline;
  int commands = 0;
  while (auto record = reader.Next()) {
    if (std::holds_alternative<bcm::estimation::GroundTruthRecord>(*record)) continue;
    if (!pipeline) {  // learn for the first learn_s seconds of the log
      const double t0 = bcm::estimation::RecordTime(*record);
      pipeline.emplace(reader.header(), RoomOptions(t0 + learn_s), body);
    }
    pipeline->Add(*record);  // a robot: AddOdometry / AddScan / AddCamera
    for (const Snapshot& s : pipeline->TakeSnapshots()) {
      Print(s);
      commands += static_cast<int>(s.commands.size());
    }
  }
  if (!pipeline) throw bcm::InputError(log_path + ": no sensor record");
  pipeline->Finish();
  for (const Snapshot& s : pipeline->TakeSnapshots()) Print(s);
  std::cout << "pipeline: " << pipeline->summary().BriefReport() << "\n"
            << "commands: " << commands << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::cerr << "usage: robot_loop LOG.jsonl BODY_MODEL [LEARN_SECONDS]\n";
    return 2;
  }
  try {
    return Run(argv[1], argv[2], argc == 4 ? std::stod(argv[3]) : 60.0);
  } catch (const bcm::InputError& e) {
    std::cerr << "robot_loop: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "robot_loop: " << e.what() << "\n";
    return 1;
  }
}
