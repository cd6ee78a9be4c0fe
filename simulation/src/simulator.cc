#include "bcm/simulation/simulator.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"
#include "bcm/simulation/body_model.h"
#include "bcm/simulation/eth_ucy_reader.h"

#include "sim_random.h"

namespace bcm::simulation {
namespace {

using estimation::LogRecord;
using estimation::Pose2;

// SplitMix64: independent seeds for the random streams from one seed.
std::uint64_t SplitMix(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Ticks per period of `rate_hz` at `step_hz`, or 0 if it does not divide.
long long Divisor(double step_hz, double rate_hz) {
  const double ratio = step_hz / rate_hz;
  const long long n = std::llround(ratio);
  if (n < 1 || std::abs(ratio - static_cast<double>(n)) > 1e-9 * ratio) return 0;
  return n;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string SimulationSummary::BriefReport() const {
  std::ostringstream s;
  s << "simulated " << sim_time_s << " s in " << steps << " steps: " << odometry_records
    << " odometry, " << scan_records << " scans, " << camera_records << " camera frames ("
    << skeletons << " skeletons), " << ground_truth_records << " ground truth; " << visitors
    << " visitors (" << arrivals_refused << " arrivals refused), robot held by people for "
    << robot_blocked_steps << " steps, in collision for " << robot_collision_steps
    << " steps, touched by people for " << robot_person_contact_steps << " steps";
  return s.str();
}

bool Simulator::Options::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "})
      .InRange("step_hz", step_hz, 1.0, 10000.0, "[1, 10000]")
      .AtLeast("min_observable_beams", min_observable_beams, 1)
      .ok();
}

Simulator::~Simulator() = default;

Simulator::Simulator(const Options& options, const Scenario& scenario, std::uint64_t seed)
    : options_(options), scenario_(scenario) {
  ThrowIfInvalid<std::invalid_argument>(options, "Simulator::Options: ");
  scenario_.Validate();
  auto check_rate = [&](const char* field, double rate_hz) {
    if (Divisor(options_.step_hz, rate_hz) == 0) {
      std::ostringstream s;
      s << "Simulator: " << field << " = " << rate_hz
        << " Hz does not divide step_hz = " << options_.step_hz
        << " (each rate must be step_hz / n for an integer n)";
      throw std::invalid_argument(s.str());
    }
  };
  check_rate("robot.odometry_rate_hz", scenario_.robot.odometry_rate_hz);
  check_rate("ground_truth_rate_hz", scenario_.ground_truth_rate_hz);
  if (scenario_.laser) check_rate("sensors.laser.rate_hz", scenario_.laser->setup.rate_hz);
  if (scenario_.camera) check_rate("sensors.camera.rate_hz", scenario_.camera->setup.rate_hz);

  std::uint64_t state = seed;
  arrival_rng_.seed(SplitMix(&state));
  laser_rng_.seed(SplitMix(&state));
  camera_rng_.seed(SplitMix(&state));
  const std::uint64_t robot_seed = SplitMix(&state);
  std::uint64_t visitor_seed_state = SplitMix(&state);

  navigator_ = std::make_shared<Navigator>(scenario_.world, 0.2);
  robot_ = std::make_unique<Robot>(scenario_.robot.options,
                                   scenario_.robot.start.value_or(scenario_.world.robot_post),
                                   robot_seed);
  if (!scenario_.robot.route.empty()) {
    robot_->Execute(RobotCommand::FollowRoute(scenario_.robot.route, scenario_.robot.loop));
  }
  if (scenario_.laser) {
    LaserModel::Options lo = LaserModel::Options::FromSetup(scenario_.laser->setup);
    lo.spurious_max_range_probability = scenario_.laser->spurious_max_range_probability;
    laser_.emplace(lo);
  }
  if (scenario_.camera) camera_.emplace(scenario_.camera->setup, scenario_.camera->model);
  static_scene_ = scenario_.world.ToScene();

  // Replays first (their ids come from the data), then scripted visitors.
  int max_id = 0;
  for (const ReplaySource& source : scenario_.replays) {
    const EthUcyData data = ReadEthUcy(source.path);
    for (const Trajectory& trajectory : data.people) {
      const int id = trajectory.id + source.id_offset;
      visitors_.push_back(Visitor::Replay(id, trajectory, source.T_map_data, source.time_offset_s));
      visitor_info_.push_back({id,
                               VisitorKind::kReplay,
                               source.path,
                               visitors_.back().arrival_s(),
                               visitors_.back().departure_s()});
      max_id = std::max(max_id, id);
    }
  }
  next_id_ = max_id + 1;
  for (std::size_t i = 0; i < scenario_.scripted.size(); ++i) {
    const ScriptedVisitor& sv = scenario_.scripted[i];
    const int id = next_id_++;
    visitors_.emplace_back(id,
                           sv.program,
                           navigator_,
                           sv.arrival_s,
                           sv.speed_mps.value_or(scenario_.speed.mean_mps),
                           SplitMix(&visitor_seed_state),
                           sv.start,
                           VisitorKind::kScripted);
    visitor_info_.push_back(
        {id, VisitorKind::kScripted, sv.label, sv.arrival_s, visitors_.back().departure_s()});
  }
  summary_.visitors = visitors_.size();
  const ArrivalProcess& a = scenario_.arrivals;
  next_arrival_s_ = a.rate_per_min > 0.0
                        ? a.start_s + internal::Exponential(arrival_rng_, a.rate_per_min / 60.0)
                        : 1e300;
  last_tick_ = std::llround(scenario_.duration_s * options_.step_hz);
}

estimation::LogHeader Simulator::Header(const std::string& source) const {
  estimation::LogHeader header;
  header.source = source;
  if (scenario_.laser) header.laser = scenario_.laser->setup;
  if (scenario_.camera) header.camera = scenario_.camera->setup;
  return header;
}

double Simulator::time() const { return static_cast<double>(tick_) / options_.step_hz; }

bool Simulator::finished() const { return tick_ > last_tick_; }

bool Simulator::Every(double rate_hz) const {
  return tick_ % Divisor(options_.step_hz, rate_hz) == 0;
}

double Simulator::DrawSpeed() {
  const SpeedDistribution& s = scenario_.speed;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double v = s.mean_mps + s.sd_mps * internal::Normal01(arrival_rng_);
    if (v >= s.min_mps && v <= s.max_mps) return v;
  }
  return s.mean_mps;  // sd huge against [min, max]: practically unreachable
}

void Simulator::Arrivals(double t) {
  const ArrivalProcess& a = scenario_.arrivals;
  while (next_arrival_s_ <= t && next_arrival_s_ <= a.end_s) {
    const double arrival = next_arrival_s_;
    next_arrival_s_ += internal::Exponential(arrival_rng_, a.rate_per_min / 60.0);
    const long long present =
        std::count_if(visitors_.begin(), visitors_.end(), [](const Visitor& v) {
          return v.kind() == VisitorKind::kRandom && !v.gone();
        });
    // The program and speed are drawn even for a refused arrival, so that
    // the stream of later visitors does not depend on the room's occupancy.
    const Program program = RandomNormalProgram(scenario_.world, a.mix, arrival_rng_);
    const double speed = DrawSpeed();
    const std::uint64_t seed = arrival_rng_();
    if (present >= a.max_present) {
      ++summary_.arrivals_refused;
      continue;
    }
    const int id = next_id_++;
    visitors_.emplace_back(
        id, program, navigator_, arrival, speed, seed, std::nullopt, VisitorKind::kRandom);
    visitor_info_.push_back(
        {id, VisitorKind::kRandom, "random", arrival, visitors_.back().departure_s()});
    ++summary_.visitors;
  }
}

std::vector<estimation::PersonTruth> Simulator::PeopleNow() const {
  std::vector<estimation::PersonTruth> people;
  for (const Visitor& v : visitors_) {
    if (v.present()) people.push_back(v.truth());
  }
  std::sort(people.begin(), people.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return people;
}

bool Simulator::AskToLeave(int id) {
  for (Visitor& v : visitors_) {
    if (v.id() == id) {
      const bool ok = v.AskToLeave(time());
      if (ok) {
        for (VisitorInfo& info : visitor_info_) {
          if (info.id == id) info.departure_s = v.departure_s();
        }
      }
      return ok;
    }
  }
  return false;
}

void Simulator::EmitScan(double t, const RecordSink& sink) {
  const estimation::LaserSetup& setup = scenario_.laser->setup;
  Scene scene = static_scene_;
  for (const Visitor& v : visitors_) {
    if (!v.present()) continue;
    for (const Circle& c : LegCircles(
             v.shape(), v.body_state(), v.T_map_person(), kPersonIdBase + v.id(), setup.height_m)) {
      scene.AddCircle(c.center, c.radius_m, c.id);
    }
  }
  const Pose2 T_map_laser = robot_->T_map_base() * setup.T_base_laser;
  estimation::ScanRecord record;
  record.scan = laser_->Scan(t, T_map_laser, scene, laser_rng_);
  sink(record);
  ++summary_.scan_records;
  if (!options_.record_observations) return;
  // Noiseless beams: who is the first hit of how many beams.
  std::map<int, int> beams;
  for (int i = 0; i < setup.num_beams; ++i) {
    const double angle = T_map_laser.theta() + setup.angle_min_rad + i * setup.angle_increment_rad;
    const RayHit hit = scene.CastRay(
        T_map_laser.translation(), {std::cos(angle), std::sin(angle)}, setup.range_max_m);
    if (hit.hit && hit.id >= kPersonIdBase && hit.range_m >= setup.range_min_m) ++beams[hit.id];
  }
  for (const Visitor& v : visitors_) {
    if (!v.present()) continue;
    auto it = beams.find(kPersonIdBase + v.id());
    if (it != beams.end() && it->second >= options_.min_observable_beams) {
      observations_.push_back({t, v.id(), v.truth().p_map, it->second});
    }
  }
}

void Simulator::EmitCamera(double t, const RecordSink& sink) {
  std::vector<PersonInView> people;
  for (const Visitor& v : visitors_) {
    if (!v.present()) continue;
    PersonInView view;
    // Person ids in the scene are offset (kPersonIdBase) so that no person
    // shares an id with a wall or object: the camera ignores the own id.
    view.id = kPersonIdBase + v.id();
    view.T_map_person = v.T_map_person();
    view.joints_person = PoseBody(v.shape(), v.body_state());
    people.push_back(view);
  }
  estimation::CameraRecord record =
      camera_->Render(t, robot_->T_map_base(), people, static_scene_, camera_rng_);
  summary_.skeletons += record.people.size();
  sink(record);
  ++summary_.camera_records;
}

void Simulator::Step(const RecordSink& sink) {
  if (finished()) throw InputError("Simulator::Step: the scenario's duration is over");
  const double dt = 1.0 / options_.step_hz;
  const double t = time();
  if (started_) {
    std::vector<Eigen::Vector2d> people;
    for (const Visitor& v : visitors_) {
      if (v.present()) people.push_back(v.truth().p_map);
    }
    robot_->Step(dt, people);
    if (robot_->blocked()) ++summary_.robot_blocked_steps;
    const Eigen::Vector2d p_robot = robot_->T_map_base().translation();
    const double radius = robot_->options().radius_m;
    if (!scenario_.world.IsFree(p_robot, radius)) ++summary_.robot_collision_steps;
    bool contact = false;
    for (const Eigen::Vector2d& p : people) contact |= (p - p_robot).norm() < radius + 0.2;
    if (contact) ++summary_.robot_person_contact_steps;
  }
  started_ = true;
  Arrivals(t);
  for (Visitor& v : visitors_) v.Update(t);
  visitors_.erase(
      std::remove_if(visitors_.begin(), visitors_.end(), [](const Visitor& v) { return v.gone(); }),
      visitors_.end());

  if (Every(scenario_.robot.odometry_rate_hz)) {
    sink(estimation::OdometryRecord{
        t, robot_->T_odom_base(), robot_->v_mps(), robot_->omega_radps()});
    ++summary_.odometry_records;
  }
  if (laser_ && Every(scenario_.laser->setup.rate_hz)) EmitScan(t, sink);
  if (camera_ && Every(scenario_.camera->setup.rate_hz)) EmitCamera(t, sink);
  if (Every(scenario_.ground_truth_rate_hz)) {
    estimation::GroundTruthRecord record;
    record.t = t;
    record.T_map_base = robot_->T_map_base();
    record.people = PeopleNow();
    robot_path_.push_back(robot_->T_map_base().translation());
    for (const auto& person : record.people) person_paths_[person.id].push_back(person.p_map);
    if (options_.ground_truth) {
      sink(record);
      ++summary_.ground_truth_records;
    }
  }
  summary_.sim_time_s = t;
  ++summary_.steps;
  ++tick_;
}

void Simulator::RunUntil(double t_s, const RecordSink& sink) {
  while (!finished() && time() <= t_s) Step(sink);
}

SimulationSummary Simulator::Run(const RecordSink& sink) {
  while (!finished()) Step(sink);
  return summary_;
}

void WriteObservationsCsv(const std::vector<ObservedPerson>& observations,
                          const std::string& path) {
  std::ostringstream out;
  out << "t,id,x,y\n" << std::setprecision(10);
  for (const ObservedPerson& o : observations) {
    out << o.t << "," << o.id << "," << o.p_map.x() << "," << o.p_map.y() << "\n";
  }
  WriteFileAtomically(path, out.str());
}

void WriteVisitorsCsv(const std::vector<VisitorInfo>& visitors, const std::string& path) {
  std::ostringstream out;
  out << "id,kind,label,arrival_s,departure_s\n" << std::setprecision(10);
  for (const VisitorInfo& v : visitors) {
    out << v.id << "," << ToString(v.kind) << "," << CsvField(v.label) << "," << v.arrival_s << ","
        << v.departure_s << "\n";
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace bcm::simulation
