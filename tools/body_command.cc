// `bcm body train` / `bcm body eval`: body behavior recognition (GRU-DHN,
// paper Sec. 2.2) on UTKinect-format skeleton folders (joints_sXX_eYY.txt +
// actionLabel.txt), 5-frame windows shifted by 1 at 5 fps projected to 2D
// (docs/body-behavior.md).
//
//   bcm body train --data DIR --protocol body-3 --subjects s01,s02,s03 --out body.model
//   bcm body train --simulated --out stand_sit_pick_up.model   # the cognitive map's classes
//   bcm body eval --model body.model --data DIR --protocol body-3 --subjects s04,s05 --json
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"
#include "bcm/evaluation/body/body_evaluation.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/simulation/body_training.h"
#include "bcm/simulation/scenario.h"

#include "command.h"

namespace bcm::tools {
namespace {

using evaluation::UtkinectProtocol;
using perception::BodyModel;

struct BodyTrainArgs {
  std::string data;
  std::string protocol = "body-3";
  std::string subjects;
  std::string out;
  std::string curve;
  std::string kind = "gru_dhn";
  int width = 32;
  int layers = 2;
  int units = 8;
  int max_units = 32;
  int epochs = 80;
  int patience = 25;
  int phases = 3;
  double learning_rate = 3e-3;
  std::uint64_t seed = 1;
  bool simulated = false;  // the simulator's stand / sit / pick up data instead of --data
  double scale = 0.5;      // --simulated: x the paper's Table 2 window counts
};

struct BodyEvalArgs {
  std::string model;
  std::string data;
  std::string protocol = "body-3";
  std::string subjects;
  bool json = false;
};

// "s01,s02" -> {"s01", "s02"}; empty items are an error (LoadUtkinect
// checks the names and that each subject is in the folder).
std::vector<std::string> SplitSubjects(const std::string& list, const std::string& command) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) {
      throw InputError("body " + command + ": --subjects '" + list +
                       "' has an empty item (give e.g. s01,s02,s03)");
    }
    out.push_back(item);
  }
  return out;
}

evaluation::UtkinectDataset LoadData(const std::string& folder,
                                     const std::vector<std::string>& subjects,
                                     const std::string& command) {
  evaluation::UtkinectOptions options;
  options.subjects = subjects;
  try {
    return evaluation::LoadUtkinect(folder, options);
  } catch (const ParseError&) {
    throw;
  } catch (const InputError& e) {
    throw InputError("body " + command + ": " + e.what());
  }
}

// --simulated: the tour guide's start-up model (simulation/body_training.h)
// on the builtin exhibition's camera, seen from its robot, saved.
int RunSimulatedBodyTrain(const BodyTrainArgs& a) {
  if (!a.data.empty() || !a.subjects.empty())
    throw InputError(
        "body train: --simulated trains on simulated people; --data and --subjects "
        "are for UTKinect-format data");
  const simulation::Scenario s = simulation::BuiltinExhibitionScenario();
  simulation::BodyTrainingReport r;
  const BodyModel model = simulation::TrainSimulatedBodyModel(
      *s.camera, s.robot.options.max_v_mps, s.robot.options.max_omega_radps, a.scale, a.seed, &r);
  SaveBodyModel(model, a.out);
  std::cout << "saved " << a.out << " (classes stand, sit, pick_up; " << r.windows
            << " simulated windows, " << r.epochs << " epochs, validation accuracy "
            << r.validation_accuracy << ")\n";
  return 0;
}

int RunBodyTrain(const BodyTrainArgs& a) {
  if (a.simulated) return RunSimulatedBodyTrain(a);
  if (a.data.empty() || a.subjects.empty())
    throw InputError("body train: --data and --subjects are required (or --simulated)");
  const UtkinectProtocol protocol = evaluation::UtkinectProtocolFromString(a.protocol);
  const perception::BodyNetworkKind kind = perception::BodyNetworkKindFromString(a.kind);
  if (kind == perception::BodyNetworkKind::kHighway) {
    throw InputError("body train: --kind highway is not offered (gru_dhn or dhn)");
  }
  const std::vector<std::string> subjects = SplitSubjects(a.subjects, "train");
  if (subjects.empty()) throw InputError("body train: --subjects is empty (give e.g. s01,s02,s03)");
  const auto data = LoadData(a.data, subjects, "train");
  evaluation::UtkinectWindowOptions window_options;
  window_options.phases = a.phases;
  ThrowIfInvalid(window_options, "body train: --phases: ");
  const auto windows = evaluation::MakeUtkinectWindows(data, protocol, window_options);
  std::cerr << "train " << a.subjects << " (" << a.protocol << ", " << a.phases
            << " phases): " << windows.summary.BriefReport() << "\n";
  if (windows.samples.empty()) {
    throw InputError("body train: no " + a.protocol + " windows in subjects " + a.subjects +
                     " of '" + a.data + "'");
  }

  perception::BodyNetworkConfig config;
  config.kind = kind;
  config.width = a.width;
  config.layers = a.layers;
  config.growing_units.assign(a.layers > 0 ? a.layers : 0, a.units);
  config.num_classes = static_cast<int>(windows.class_names.size());
  ThrowIfInvalid(config, "body train: network options: ");
  perception::BodyTrainerOptions options;
  options.max_epochs = a.epochs;
  options.patience = a.patience;
  options.learning_rate = a.learning_rate;
  options.seed = a.seed;
  options.growth.max_units = a.max_units;
  ThrowIfInvalid(options, "body train: training options: ");

  BodyModel model;
  model.network = perception::BodyNetwork(config);
  model.network.InitializeRandom(a.seed);
  model.class_names = windows.class_names;
  std::ostringstream csv;
  csv << "epoch,train_loss,train_accuracy,validation_loss,validation_accuracy,growing_units\n";
  const auto summary = perception::TrainBodyNetwork(
      options, windows.samples, &model.network, [&](const perception::BodyEpochRecord& r) {
        std::string units;
        for (int n : r.growing_units) units += (units.empty() ? "" : " ") + std::to_string(n);
        std::cerr << "epoch " << r.epoch << " loss " << r.train_loss << " train acc "
                  << r.train_accuracy << " val loss " << r.validation_loss << " val acc "
                  << r.validation_accuracy << " n [" << units << "]\n";
        csv << r.epoch << ',' << r.train_loss << ',' << r.train_accuracy << ',' << r.validation_loss
            << ',' << r.validation_accuracy << ',' << units << '\n';
      });
  for (const auto& line : summary.growth) std::cerr << "growth: " << line << "\n";
  std::cerr << summary.BriefReport() << "\n";
  SaveBodyModel(model, a.out);
  if (!a.curve.empty()) WriteFileAtomically(a.curve, csv.str());
  std::cout << "saved " << a.out << " (" << perception::ToString(kind) << ", "
            << model.network.NumParameters() << " parameters, best epoch " << summary.best_epoch
            << ")\n";
  return 0;
}

int RunBodyEval(const BodyEvalArgs& a) {
  const UtkinectProtocol protocol = evaluation::UtkinectProtocolFromString(a.protocol);
  const std::vector<std::string> subjects = SplitSubjects(a.subjects, "eval");
  BodyModel model;
  perception::LoadBodyModel(a.model, &model);
  const auto data = LoadData(a.data, subjects, "eval");
  evaluation::UtkinectWindowOptions window_options;
  window_options.window_frames = model.network.config().window_frames;
  const auto windows = evaluation::MakeUtkinectWindows(data, protocol, window_options);
  if (windows.class_names != model.class_names) {
    std::string model_names, protocol_names;
    for (const auto& n : model.class_names) model_names += " " + n;
    for (const auto& n : windows.class_names) protocol_names += " " + n;
    throw InputError("body eval: model '" + a.model + "' has classes" + model_names +
                     " but protocol " + a.protocol + " has" + protocol_names);
  }
  if (windows.samples.empty()) {
    throw InputError("body eval: no " + a.protocol + " windows in '" + a.data + "'" +
                     (a.subjects.empty() ? "" : " (subjects " + a.subjects + ")"));
  }
  const auto predicted = perception::PredictBodyClasses(model.network, windows.samples);
  const auto metrics =
      evaluation::ComputeClassificationMetrics(windows.Labels(), predicted, windows.class_names);
  if (a.json) {
    std::cout << metrics.ToJson() << "\n";
  } else {
    std::cout << "eval " << (a.subjects.empty() ? "all subjects" : a.subjects) << " (" << a.protocol
              << "): " << windows.summary.BriefReport() << "\n"
              << metrics.ToTable();
  }
  return 0;
}

}  // namespace

void AddBodyCommand(CLI::App& app, CommandAction* action) {
  CLI::App* body = app.add_subcommand("body", "body behavior recognition (GRU-DHN)");
  body->require_subcommand(1);

  auto train_args = std::make_shared<BodyTrainArgs>();
  CLI::App* train =
      body->add_subcommand("train", "train on UTKinect-format skeletons, save a model file");
  train->add_option("--data", train_args->data, "folder: joints_sXX_eYY.txt + actionLabel.txt");
  train->add_option("--protocol", train_args->protocol, "body-3 or all-10")->capture_default_str();
  train->add_option("--subjects", train_args->subjects, "training subjects, e.g. s01,s02,s03");
  train->add_flag("--simulated",
                  train_args->simulated,
                  "train on the simulator's stand / sit / pick up people (the cognitive map's "
                  "classes; the model the pipeline and tour_guide --body-model take)");
  train
      ->add_option("--scale", train_args->scale, "--simulated: x the paper's Table 2 window counts")
      ->check(CLI::Range(0.01, 10.0))
      ->capture_default_str();
  train->add_option("--out", train_args->out, "model file to write")->required();
  train->add_option("--seed", train_args->seed, "seed of everything random")->capture_default_str();
  train->add_option("--epochs", train_args->epochs, "maximum epochs")->capture_default_str();
  train->add_option("--patience", train_args->patience, "early stopping patience, epochs")
      ->capture_default_str();
  train->add_option("--curve", train_args->curve, "per-epoch training curve (CSV)");
  train->add_option("--kind", train_args->kind, "gru_dhn or dhn (the plain baseline)")
      ->capture_default_str();
  train->add_option("--width", train_args->width, "pass units m")->capture_default_str();
  train->add_option("--layers", train_args->layers, "layers L")->capture_default_str();
  train->add_option("--units", train_args->units, "starting growing units n per layer")
      ->capture_default_str();
  train->add_option("--max-units", train_args->max_units, "maximum growing units per layer")
      ->capture_default_str();
  train->add_option("--phases", train_args->phases, "5 fps resampling phases (augmentation)")
      ->capture_default_str();
  train->add_option("--lr", train_args->learning_rate, "Adam learning rate")->capture_default_str();
  train->callback(
      [train_args, action]() { *action = [train_args]() { return RunBodyTrain(*train_args); }; });

  auto eval_args = std::make_shared<BodyEvalArgs>();
  CLI::App* eval = body->add_subcommand("eval", "evaluate a model on UTKinect-format skeletons");
  eval->add_option("--model", eval_args->model, "model file (bcm body train --out)")->required();
  eval->add_option("--data", eval_args->data, "folder: joints_sXX_eYY.txt + actionLabel.txt")
      ->required();
  eval->add_option("--protocol", eval_args->protocol, "body-3 or all-10")->capture_default_str();
  eval->add_option("--subjects", eval_args->subjects, "subjects to evaluate (default: all)");
  eval->add_flag("--json", eval_args->json, "print one JSON object");
  eval->callback(
      [eval_args, action]() { *action = [eval_args]() { return RunBodyEval(*eval_args); }; });
}

}  // namespace bcm::tools
