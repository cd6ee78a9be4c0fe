// `bcm hand eval`: the hand behavior identifier (22 LMA features, per-feature
// similarity, Sugeno lambda-fuzzy integral) on the MSR Action3D skeletons,
// trained on some subjects and tested on others (docs/hand-behavior.md).
// `bcm hand reference`: a generic classifier on the same intervals, the
// yardstick of what the features allow (hand_reference_classifiers.h).
//
//   bcm hand eval --set hand-5 --train s01,s03,s05 --test s07,s09 --json
//   bcm hand reference --classifier lda --shrinkage 0.1 --json
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/evaluation/datasets/msr_action3d_reader.h"
#include "bcm/evaluation/hand/hand_evaluation.h"
#include "bcm/evaluation/hand/hand_reference_classifiers.h"
#include "bcm/perception/hand/fuzzy_measure.h"

#include "command.h"

namespace bcm::tools {
namespace {

// The data and the subject split, shared by `hand eval` and `hand reference`.
struct SplitArgs {
  std::string data;
  std::string set = "hand-5";
  std::string train = "s01,s03,s05";
  std::string test = "s07,s09";
};

struct HandEvalArgs : SplitArgs {
  std::string fusion = "sugeno";
  // The defaults are those of HandEvaluationOptions (design "D" of
  // docs/hand-behavior.md); the LOSO design: --scales within-class
  // --densities loso --density-sum 2 --adaptive-scale 2 --speeds 0.8,1.25.
  std::string scales{evaluation::ToString(evaluation::HandEvaluationOptions{}.scale_method)};
  std::string densities{evaluation::ToString(evaluation::HandEvaluationOptions{}.density_method)};
  double density_sum = evaluation::HandEvaluationOptions{}.density_sum;
  double adaptive_scale = evaluation::HandEvaluationOptions{}.library.adaptive_scale_multiplier;
  std::string speeds = "none";
  int best_recordings = 1;
  bool json = false;
};

// "0.8,1.25" -> {0.8, 1.25}; "none" -> {}; InputError naming the option.
std::vector<double> ParseSpeeds(const std::string& list) {
  std::vector<double> out;
  if (list == "none") return out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v) || !(v > 0.0) ||
        v == 1.0) {
      throw InputError("hand eval: --speeds '" + list + "': '" + item +
                       "' is not a number > 0 and != 1 (or give 'none')");
    }
    out.push_back(v);
  }
  if (out.empty()) throw InputError("hand eval: --speeds is empty (give e.g. 0.8,1.25 or none)");
  return out;
}

// "s01,s03" -> {1, 3}; InputError naming the option for anything else.
std::vector<int> ParseSubjects(const std::string& list,
                               const std::string& option,
                               const std::string& command) {
  std::vector<int> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    const bool ok =
        item.size() >= 2 && item.size() <= 3 && item[0] == 's' &&
        std::all_of(item.begin() + 1, item.end(), [](char c) { return c >= '0' && c <= '9'; });
    const int n = ok ? std::atoi(item.c_str() + 1) : 0;
    if (!ok || n < 1 || n > 10) {
      throw InputError(command + ": " + option + " '" + list + "': subject '" + item +
                       "' is not s01..s10");
    }
    if (std::find(out.begin(), out.end(), n) != out.end()) {
      throw InputError(command + ": " + option + " '" + list + "' names '" + item + "' twice");
    }
    out.push_back(n);
  }
  if (out.empty()) throw InputError(command + ": " + option + " is empty (give e.g. s01,s03)");
  return out;
}

std::string SubjectName(int s) {
  std::ostringstream out;
  out << "s" << std::setw(2) << std::setfill('0') << s;
  return out.str();
}

// The sequences of `subjects`; InputError naming a subject with no file.
evaluation::MsrAction3dDataset LoadSplit(const std::string& folder,
                                         const std::vector<int>& actions,
                                         const std::vector<int>& subjects,
                                         const std::string& option,
                                         const std::string& command) {
  evaluation::MsrAction3dOptions o;
  o.actions = actions;
  o.subjects = subjects;
  std::string names;
  for (int s : subjects) names += (names.empty() ? "" : ",") + SubjectName(s);
  evaluation::MsrAction3dDataset data;
  try {
    data = evaluation::LoadMsrAction3d(folder, o);
  } catch (const InputError& e) {
    throw InputError(command + ": " + option + " " + names + ": " + e.what());
  }
  for (int s : subjects) {
    const bool present = std::any_of(data.sequences.begin(),
                                     data.sequences.end(),
                                     [s](const auto& q) { return q.subject == s; });
    if (!present) {
      throw InputError(command + ": " + option + " subject " + SubjectName(s) +
                       " has no usable skeleton file in '" + folder + "' for this set");
    }
  }
  return data;
}

struct Split {
  std::vector<evaluation::LabelledSkeletonSequence> train, test;
};

// The MSR Action3D sequences of a set's actions for the training and test
// subjects (`command` names the command in messages).
Split LoadTrainTest(const SplitArgs& args, const std::string& command) {
  const evaluation::MsrActionSet set = evaluation::MsrActionSetFromString(args.set);
  const std::vector<int> train_subjects = ParseSubjects(args.train, "--train", command);
  const std::vector<int> test_subjects = ParseSubjects(args.test, "--test", command);
  for (int s : train_subjects) {
    if (std::find(test_subjects.begin(), test_subjects.end(), s) != test_subjects.end()) {
      throw InputError(command + ": subject " + SubjectName(s) +
                       " is in both --train and --test (the splits must be disjoint)");
    }
  }
  std::string folder = args.data;
  if (folder.empty()) {
    const char* env = std::getenv("BCM_SHARED_DIR");
    folder = std::string(env ? env : BCM_SHARED_DIR_DEFAULT) + "/data/skeletons/msr_action3d";
  }
  if (!std::filesystem::is_directory(folder)) {
    throw InputError(command + ": --data '" + folder + "' is not a folder");
  }
  const std::vector<int> actions = evaluation::MsrActionSetActions(set);
  Split split;
  split.train =
      evaluation::LabelMsrAction3d(LoadSplit(folder, actions, train_subjects, "--train", command));
  split.test =
      evaluation::LabelMsrAction3d(LoadSplit(folder, actions, test_subjects, "--test", command));
  return split;
}

int RunHandEval(const HandEvalArgs& args) {
  const perception::FuzzyIntegral fusion = perception::FuzzyIntegralFromString(args.fusion);
  const Split split = LoadTrainTest(args, "hand eval");
  const auto& train = split.train;
  const auto& test = split.test;

  evaluation::HandEvaluationOptions options;
  options.library.integral = fusion;
  options.scale_method = evaluation::HandScaleMethodFromString(args.scales);
  options.density_method = evaluation::HandDensityMethodFromString(args.densities);
  options.density_sum = args.density_sum;
  options.library.adaptive_scale_multiplier = args.adaptive_scale;
  options.library.best_recordings = args.best_recordings;
  options.library_speeds = ParseSpeeds(args.speeds);
  ThrowIfInvalid(options, "hand eval: invalid option: ");
  const evaluation::HandEvaluation e = evaluation::EvaluateHandBehaviors(train, test, options);

  if (args.json) {
    nlohmann::json j;
    j["accuracy"] = e.accuracy;
    j["sequence_accuracy"] = e.sequence_accuracy;
    j["intervals"] = e.intervals;
    j["sequences"] = e.sequences;
    j["confusion"] = e.confusion;
    j["unidentified"] = e.unidentified;
    j["labels"] = e.labels;
    j["feature_fscore"] = e.feature_fscore;
    j["densities"] = e.densities_used;
    j["feature_loso_accuracy"] = e.loso_densities.accuracy;
    j["feature_scales"] = e.feature_scales;
    j["scales"] = args.scales;
    j["density_method"] = args.densities;
    j["density_sum"] = args.density_sum;
    j["adaptive_scale"] = args.adaptive_scale;
    j["speeds"] = options.library_speeds;
    j["best_recordings"] = args.best_recordings;
    std::vector<std::string> names;
    for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
      names.emplace_back(perception::ToString(static_cast<perception::LmaFeature>(f)));
    }
    j["feature_names"] = names;
    j["set"] = args.set;
    j["fusion"] = args.fusion;
    j["train"] = args.train;
    j["test"] = args.test;
    j["train_sequences"] = train.size();
    j["recordings"] = e.recordings;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "bcm hand eval: set " << args.set << ", train " << args.train << " (" << train.size()
            << " sequences), test " << args.test << " (" << test.size() << " sequences), fusion "
            << args.fusion << ", scales " << args.scales << ", densities " << args.densities
            << " (sum " << args.density_sum << "), adaptive scale " << args.adaptive_scale
            << ", speeds " << args.speeds << "\n";
  std::cout << e.BriefReport();
  return 0;
}

struct HandReferenceArgs : SplitArgs {
  std::string classifier = "knn";
  evaluation::IntervalClassifier::Options options;
  double interval_s = perception::IntervalRecorder::Options{}.interval_s;
  int samples = perception::IntervalRecorder::Options{}.num_samples;
  bool json = false;
};

// `bcm hand reference`: a generic classifier on the same intervals as `bcm
// hand eval`, to measure what the 22 features of an interval allow.
int RunHandReference(const HandReferenceArgs& args) {
  evaluation::IntervalClassifier::Options c = args.options;
  c.method = evaluation::IntervalClassifierMethodFromString(args.classifier);
  ThrowIfInvalid(c, "hand reference: invalid option: ");
  evaluation::HandEvaluationOptions features;
  features.intervals.interval_s = args.interval_s;
  features.intervals.num_samples = args.samples;
  features.library.num_samples = args.samples;
  ThrowIfInvalid(features, "hand reference: invalid option: ");
  const Split split = LoadTrainTest(args, "hand reference");
  const evaluation::IntervalClassifierEvaluation e =
      evaluation::EvaluateIntervalClassifier(split.train, split.test, features, c);
  if (args.json) {
    nlohmann::json j;
    j["accuracy"] = e.scores.accuracy;
    j["sequence_accuracy"] = e.scores.sequence_accuracy;
    j["intervals"] = e.scores.intervals;
    j["correct"] = e.scores.correct;
    j["sequences"] = e.scores.sequences;
    j["sequences_correct"] = e.scores.sequences_correct;
    j["confusion"] = e.scores.confusion;
    j["labels"] = e.labels;
    j["train_intervals"] = e.train_intervals;
    j["dimensions"] = e.dimensions_used;
    j["classifier"] = args.classifier;
    j["k"] = c.k;
    j["shrinkage"] = c.shrinkage;
    j["l2"] = c.l2;
    j["interval_s"] = args.interval_s;
    j["samples"] = args.samples;
    j["set"] = args.set;
    j["train"] = args.train;
    j["test"] = args.test;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "bcm hand reference: set " << args.set << ", train " << args.train << " ("
            << split.train.size() << " sequences, " << e.train_intervals << " intervals), test "
            << args.test << ", classifier " << args.classifier << " (k " << c.k << ", shrinkage "
            << c.shrinkage << ", l2 " << c.l2 << "), intervals " << args.interval_s << " s x "
            << args.samples << " samples, " << e.dimensions_used << " dimensions\n"
            << "accuracy " << e.scores.accuracy << " (" << e.scores.correct << "/"
            << e.scores.intervals << " intervals), sequence accuracy " << e.scores.sequence_accuracy
            << " (" << e.scores.sequences_correct << "/" << e.scores.sequences << ")\n";
  return 0;
}

// --data, --set, --train, --test.
void AddSplitOptions(CLI::App* cmd, SplitArgs* args) {
  cmd->add_option("--data",
                  args->data,
                  "folder of aAA_sSS_eEE_skeleton3D.txt files "
                  "(default: $BCM_SHARED_DIR/data/skeletons/msr_action3d)");
  cmd->add_option("--set", args->set, "learnt behaviors: hand-5 or all-20")->capture_default_str();
  cmd->add_option("--train", args->train, "training subjects, e.g. s01,s03,s05")
      ->capture_default_str();
  cmd->add_option("--test", args->test, "test subjects, e.g. s07,s09")->capture_default_str();
}

}  // namespace

void AddHandCommand(CLI::App& app, CommandAction* action) {
  CLI::App* hand =
      app.add_subcommand("hand", "hand behavior identification (LMA + fuzzy integral)");
  hand->require_subcommand(1);
  auto args = std::make_shared<HandEvalArgs>();
  CLI::App* eval = hand->add_subcommand(
      "eval", "train on some MSR Action3D subjects, identify every 1 s interval of the others");
  AddSplitOptions(eval, args.get());
  eval->add_option("--fusion", args->fusion, "fuzzy integral: sugeno or choquet")
      ->capture_default_str();
  eval->add_option("--scales", args->scales, "feature scales: within-class or pair-quantile")
      ->capture_default_str();
  eval->add_option("--densities",
                   args->densities,
                   "densities: loso (leave-one-subject-out accuracy) or fscore (paper Eq. 19)")
      ->capture_default_str();
  eval->add_option(
          "--density-sum", args->density_sum, "densities scaled to this sum; 0 = as learnt")
      ->capture_default_str();
  eval->add_option("--adaptive-scale",
                   args->adaptive_scale,
                   "scale multiplier of the observed interval's median distance; 0 = fixed scales")
      ->capture_default_str();
  eval->add_option("--speeds",
                   args->speeds,
                   "playback speeds of time-scaled training copies in the library, or none")
      ->capture_default_str();
  eval->add_option(
          "--best-recordings", args->best_recordings, "behavior score = mean of its k best")
      ->capture_default_str();
  eval->add_flag("--json", args->json, "print one JSON object");
  eval->callback([args, action]() { *action = [args]() { return RunHandEval(*args); }; });

  auto ref = std::make_shared<HandReferenceArgs>();
  CLI::App* reference = hand->add_subcommand(
      "reference",
      "a generic classifier (k-NN, shrinkage LDA, softmax) on the same intervals as eval: "
      "what the 22 LMA features of an interval allow");
  AddSplitOptions(reference, ref.get());
  reference->add_option("--classifier", ref->classifier, "knn, lda or softmax")
      ->capture_default_str();
  reference->add_option("--k", ref->options.k, "knn: neighbours")->capture_default_str();
  reference->add_option("--shrinkage", ref->options.shrinkage, "lda: covariance shrinkage")
      ->capture_default_str();
  reference->add_option("--l2", ref->options.l2, "softmax: weight decay")->capture_default_str();
  reference->add_option("--interval-s", ref->interval_s, "interval length (s)")
      ->capture_default_str();
  reference->add_option("--samples", ref->samples, "samples per interval")->capture_default_str();
  reference->add_flag("--json", ref->json, "print one JSON object");
  reference->callback([ref, action]() { *action = [ref]() { return RunHandReference(*ref); }; });
}

}  // namespace bcm::tools
