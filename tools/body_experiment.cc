// bcm_body_experiment: trains and evaluates body behavior recognition on
// the UTKinect-Action3D skeletons (projected to 2D, 5 fps, 5-frame
// windows): the GRU-DHN, the plain DHN and the nearest-class-mean baseline,
// on the same subject split. Prints each method's Table 3 style metrics and
// JSON; optionally saves the GRU-DHN model and a per-epoch training curve
// (CSV: epoch, GRU-DHN and DHN validation accuracy, as paper Fig. 11; PNG:
// validation accuracy and training loss per epoch of both networks).
//
// --simulated: the paper's protocol on simulated 3-class data instead
// (bcm/simulation/skeleton_dataset.h, the Table 2 window counts by
// default): 3-fold cross-validation with the simulated people split into
// the folds (no person, hence no episode, in both training and test), the
// three methods trained on two folds and tested on the third; the pooled
// metrics over the folds and a JSON line with both networks' accuracies.
//
//   bcm_body_experiment --protocol body-3 --train s01,s02,s03 --test s04,s05
//   bcm_body_experiment --simulated --png curve.png
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/image.h"
#include "bcm/core/line_reader.h"
#include "bcm/evaluation/body/body_evaluation.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/simulation/skeleton_dataset.h"

namespace {

using namespace bcm::perception;

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Args {
  std::string data = "/work/shared/data/skeletons/utkinect";
  std::string protocol = "body-3";
  std::string train = "s01,s02,s03";
  std::string test = "s04,s05";
  int width = 32;
  int layers = 2;
  int units = 8;
  int max_units = 32;
  int epochs = 60;
  int phases = 3;
  std::uint64_t seed = 1;
  double learning_rate = 3e-3;
  int patience = 15;
  std::string out;
  std::string csv;
  std::string png;
  bool benchmark = false;
  bool simulated = false;
  double sim_scale = 1.0;  // fraction of the Table 2 window counts
  int people = 30;
  int folds = 3;
};

// One training run's curve, for the CSV and the PNG.
struct Curve {
  std::string label;  // "gru_dhn", "dhn", "gru_dhn_fold2", ...
  bool gru = true;
  std::vector<bcm::perception::BodyEpochRecord> epochs;
};

std::string Format(double v, int digits) { return bcm::FormatFixed(v, digits); }

// One panel of the training-curve figure: `value` of every curve per
// epoch, the GRU-DHN curves in one color, the DHN curves in another.
void DrawPanel(bcm::Image* image,
               int x0,
               int y0,
               int w,
               int h,
               const std::string& title,
               const std::vector<Curve>& curves,
               double (*value)(const bcm::perception::BodyEpochRecord&),
               double y_min,
               double y_max,
               int y_ticks,
               int y_digits) {
  const bcm::Rgb black{0, 0, 0}, grey{200, 200, 200};
  const bcm::Rgb gru_color{200, 40, 40}, dhn_color{40, 80, 200};
  int max_epoch = 1;
  for (const auto& c : curves) max_epoch = std::max<int>(max_epoch, c.epochs.size());
  const int left = x0 + 60, right = x0 + w - 10, top = y0 + 30, bottom = y0 + h - 40;
  const auto px = [&](double epoch) {
    return left + (right - left) * (epoch - 1.0) / std::max(1, max_epoch - 1);
  };
  const auto py = [&](double v) {
    return bottom - (bottom - top) * (std::clamp(v, y_min, y_max) - y_min) / (y_max - y_min);
  };
  image->DrawText({static_cast<double>(left), static_cast<double>(y0 + 6)}, title, black, 2);
  for (int k = 0; k <= y_ticks; ++k) {
    const double v = y_min + (y_max - y_min) * k / y_ticks;
    const double y = py(v);
    image->DrawLine({static_cast<double>(left), y}, {static_cast<double>(right), y}, grey);
    const std::string label = Format(v, y_digits);
    image->DrawText(
        {static_cast<double>(left - 8 - bcm::Image::TextWidth(label)), y - 4}, label, black);
  }
  const int x_step = max_epoch <= 20 ? 2 : max_epoch <= 50 ? 5 : 10;
  for (int e = 1; e <= max_epoch; ++e) {
    if (e != 1 && e % x_step != 0) continue;
    const double x = px(e);
    image->DrawLine({x, static_cast<double>(bottom)}, {x, static_cast<double>(bottom + 4)}, black);
    const std::string label = std::to_string(e);
    image->DrawText(
        {x - bcm::Image::TextWidth(label) / 2.0, static_cast<double>(bottom + 8)}, label, black);
  }
  image->DrawText({static_cast<double>((left + right) / 2 - 15), static_cast<double>(bottom + 22)},
                  "epoch",
                  black);
  image->DrawRect(left, top, right, bottom, black);
  for (const auto& c : curves) {
    std::vector<Eigen::Vector2d> points;
    for (const auto& r : c.epochs) points.emplace_back(px(r.epoch), py(value(r)));
    if (points.size() == 1) points.push_back(points.front());
    image->DrawPolyline(points, c.gru ? gru_color : dhn_color, 2.0);
  }
  // Legend, in the title row above the plot.
  image->FillRect(right - 200, y0 + 10, right - 182, y0 + 13, gru_color);
  image->DrawText(
      {static_cast<double>(right - 176), static_cast<double>(y0 + 8)}, "GRU-DHN", black);
  image->FillRect(right - 100, y0 + 10, right - 82, y0 + 13, dhn_color);
  image->DrawText({static_cast<double>(right - 76), static_cast<double>(y0 + 8)}, "DHN", black);
}

// The training-curve figure (paper Fig. 11): validation accuracy (left)
// and training loss (right) per epoch.
void WriteCurvePng(const std::vector<Curve>& curves,
                   const std::string& title,
                   const std::string& path) {
  double max_loss = 0.1;
  for (const auto& c : curves) {
    for (const auto& r : c.epochs) max_loss = std::max(max_loss, r.train_loss);
  }
  max_loss = std::ceil(max_loss * 5.0) / 5.0;
  // The accuracy axis from the lowest validation accuracy (rounded down to
  // a tenth) to 1, so that curves near 1 stay apart.
  double min_accuracy = 1.0;
  for (const auto& c : curves) {
    for (const auto& r : c.epochs) min_accuracy = std::min(min_accuracy, r.validation_accuracy);
  }
  const double accuracy_floor = std::min(0.9, std::floor(min_accuracy * 10.0) / 10.0);
  bcm::Image image(1200, 520);
  image.DrawText({20.0, 10.0}, title, bcm::Rgb{0, 0, 0}, 2);
  DrawPanel(
      &image,
      0,
      40,
      600,
      480,
      "validation accuracy",
      curves,
      [](const bcm::perception::BodyEpochRecord& r) { return r.validation_accuracy; },
      accuracy_floor,
      1.0,
      10,
      accuracy_floor > 0.0 ? 2 : 1);
  DrawPanel(
      &image,
      600,
      40,
      600,
      480,
      "training loss",
      curves,
      [](const bcm::perception::BodyEpochRecord& r) { return r.train_loss; },
      0.0,
      max_loss,
      5,
      2);
  bcm::WritePng(image, path);
}

// Per epoch of every curve: curve, epoch, train_loss, train_accuracy,
// validation_loss, validation_accuracy.
void WriteCurveCsv(const std::vector<Curve>& curves, const std::string& path) {
  std::ostringstream csv;
  csv << "curve,epoch,train_loss,train_accuracy,validation_loss,validation_accuracy\n";
  for (const auto& c : curves) {
    for (const auto& r : c.epochs) {
      csv << c.label << ',' << r.epoch << ',' << r.train_loss << ',' << r.train_accuracy << ','
          << r.validation_loss << ',' << r.validation_accuracy << '\n';
    }
  }
  bcm::WriteFileAtomically(path, csv.str());
}

// Inference time of one window (B = 1, T = 5) of the paper's 10 x 128
// GRU-DHN (n = 128) through the streaming classifier's code path.
int Benchmark() {
  BodyNetworkConfig config;
  config.width = 128;
  config.layers = 10;
  config.growing_units.assign(10, 128);
  BodyNetwork net(config);
  net.InitializeRandom(1);
  Eigen::MatrixXd window = Eigen::MatrixXd::Random(kBodyFrameFeatures, kBodyWindowFrames);
  BodyNetwork::Workspace ws;
  net.Forward(window, &ws);
  const int runs = 200;
  const auto start = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (int i = 0; i < runs; ++i) {
    window(0, 0) = 1e-3 * i;
    net.Forward(window, &ws);
    sink += ws.probabilities(0, 0);
  }
  const double per_window_s = Seconds(start) / runs;
  const double m = 128, n = 128, T = kBodyWindowFrames, D = kBodyFrameFeatures;
  const double flop =
      2.0 * T * (10 * (3 * n * m + 3 * n * n + 3 * m * n + 3 * m * m) + D * m) + 2.0 * 3 * m;
  std::cout << "GRU-DHN 10 x 128, " << net.NumParameters() << " parameters: window of 5 frames "
            << per_window_s * 1e3 << " ms, " << flop / 1e6 << " MFLOP, "
            << flop / per_window_s / 1e9 << " GFLOP/s (checksum " << sink << ")\n";
  return 0;
}

int Run(const Args& a) {
  const bcm::evaluation::UtkinectProtocol protocol =
      bcm::evaluation::UtkinectProtocolFromString(a.protocol);
  bcm::evaluation::UtkinectOptions train_load, test_load;
  train_load.subjects = SplitComma(a.train);
  test_load.subjects = SplitComma(a.test);
  const auto train_data = bcm::evaluation::LoadUtkinect(a.data, train_load);
  const auto test_data = bcm::evaluation::LoadUtkinect(a.data, test_load);
  bcm::evaluation::UtkinectWindowOptions train_windows;
  train_windows.phases = a.phases;
  const auto train = bcm::evaluation::MakeUtkinectWindows(train_data, protocol, train_windows);
  const auto test = bcm::evaluation::MakeUtkinectWindows(test_data, protocol, {});
  std::cout << "protocol " << a.protocol << "\ntrain (" << a.train << ", " << a.phases
            << " phases): " << train.summary.BriefReport() << "\ntest (" << a.test
            << "): " << test.summary.BriefReport() << "\n";
  const int K = static_cast<int>(train.class_names.size());

  bcm::evaluation::NearestClassMean ncm;
  ncm.Fit(train.samples, K);
  const auto ncm_metrics = bcm::evaluation::ComputeClassificationMetrics(
      test.Labels(), ncm.Predict(test.samples), test.class_names);
  std::cout << "\n== nearest class mean\n" << ncm_metrics.ToTable() << ncm_metrics.ToJson() << "\n";

  BodyTrainerOptions options;
  options.max_epochs = a.epochs;
  options.seed = a.seed;
  options.learning_rate = a.learning_rate;
  options.patience = a.patience;
  options.growth.max_units = a.max_units;
  std::vector<std::vector<double>> curves;
  std::vector<Curve> records;
  for (BodyNetworkKind kind : {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn}) {
    BodyNetworkConfig config;
    config.kind = kind;
    config.width = a.width;
    config.layers = a.layers;
    config.growing_units.assign(a.layers, a.units);
    config.num_classes = K;
    BodyModel model;
    model.network = BodyNetwork(config);
    model.network.InitializeRandom(a.seed);
    model.class_names = train.class_names;
    const auto start = std::chrono::steady_clock::now();
    std::cout << "\n== " << ToString(kind) << " (width " << a.width << ", " << a.layers
              << " layers, start n " << a.units << ", max n " << a.max_units << ")\n";
    const auto summary =
        TrainBodyNetwork(options, train.samples, &model.network, [](const BodyEpochRecord& r) {
          std::cout << "epoch " << r.epoch << " loss " << r.train_loss << " train acc "
                    << r.train_accuracy << " val acc " << r.validation_accuracy << "\n";
        });
    const double train_s = Seconds(start);
    for (const auto& line : summary.growth) std::cout << "growth: " << line << "\n";
    std::cout << summary.BriefReport() << "\ntraining time " << train_s << " s, "
              << model.network.NumParameters() << " parameters\n";
    std::vector<double> curve;
    for (const auto& r : summary.epochs) curve.push_back(r.validation_accuracy);
    curves.push_back(curve);
    records.push_back(
        {std::string(ToString(kind)), kind == BodyNetworkKind::kGruDhn, summary.epochs});
    const auto metrics = bcm::evaluation::ComputeClassificationMetrics(
        test.Labels(), PredictBodyClasses(model.network, test.samples), test.class_names);
    std::cout << metrics.ToTable() << metrics.ToJson() << "\n";
    if (kind == BodyNetworkKind::kGruDhn && !a.out.empty()) {
      SaveBodyModel(model, a.out);
      std::cout << "saved " << a.out << "\n";
    }
  }
  if (!a.csv.empty()) {
    std::ostringstream csv;
    csv << "epoch,gru_dhn_validation_accuracy,dhn_validation_accuracy\n";
    const std::size_t n = std::max(curves[0].size(), curves[1].size());
    for (std::size_t e = 0; e < n; ++e) {
      csv << e + 1 << ',' << (e < curves[0].size() ? std::to_string(curves[0][e]) : "") << ','
          << (e < curves[1].size() ? std::to_string(curves[1][e]) : "") << '\n';
    }
    bcm::WriteFileAtomically(a.csv, csv.str());
  }
  if (!a.png.empty()) {
    WriteCurvePng(records, "UTKinect " + a.protocol + ", train " + a.train, a.png);
    std::cout << "wrote " << a.png << "\n";
  }
  return 0;
}

// The paper's protocol on simulated data: k-fold cross-validation over the
// simulated people.
int RunSimulated(const Args& a) {
  if (a.folds < 2) throw bcm::InputError("--folds = " + std::to_string(a.folds) + " must be >= 2");
  if (!(a.sim_scale > 0.0 && a.sim_scale <= 10.0)) {
    throw bcm::InputError("--sim-scale = " + std::to_string(a.sim_scale) + " must be in (0, 10]");
  }
  if (a.people < a.folds) {
    throw bcm::InputError("--people = " + std::to_string(a.people) +
                          " must be >= --folds = " + std::to_string(a.folds));
  }
  bcm::simulation::SkeletonDatasetOptions sim;
  for (auto& n : sim.windows_per_class) n = static_cast<int>(std::lround(n * a.sim_scale));
  sim.people = a.people;
  auto start = std::chrono::steady_clock::now();
  const auto data = bcm::simulation::MakeSkeletonDataset(sim, a.seed);
  std::cout << "simulated: " << data.summary.BriefReport() << " (" << Seconds(start) << " s)\n";

  // Encode; the group of a window is its episode (a labelled interval).
  std::vector<BodySample> samples;
  std::vector<int> fold_of;
  int not_normalisable = 0;
  for (const auto& w : data.windows) {
    BodySample sample;
    if (!EncodeBodyWindow(w.frames, &sample.window)) {
      ++not_normalisable;
      continue;
    }
    sample.label = static_cast<int>(w.body);
    sample.group = w.episode;
    samples.push_back(std::move(sample));
    fold_of.push_back(w.person % a.folds);
  }
  std::vector<std::string> class_names;
  for (int c = 0; c < bcm::perception::kNumBodyBehaviors; ++c)
    class_names.emplace_back(ToString(static_cast<bcm::perception::BodyBehavior>(c)));
  const int K = static_cast<int>(class_names.size());
  std::cout << samples.size() << " windows encoded, " << not_normalisable
            << " not normalisable (no centre or torso length); " << a.folds << " folds by person ("
            << a.people << " people)\n";

  BodyTrainerOptions options;
  options.max_epochs = a.epochs;
  options.seed = a.seed;
  options.learning_rate = a.learning_rate;
  options.patience = a.patience;
  options.growth.max_units = a.max_units;

  const BodyNetworkKind kinds[] = {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn};
  std::vector<int> truth, ncm_pred, pred[2];
  std::vector<double> fold_accuracy[3];  // gru_dhn, dhn, ncm
  double train_seconds[2] = {0.0, 0.0};
  std::vector<Curve> curves;
  for (int f = 0; f < a.folds; ++f) {
    std::vector<BodySample> train, test;
    for (std::size_t i = 0; i < samples.size(); ++i)
      (fold_of[i] == f ? test : train).push_back(samples[i]);
    std::vector<int> labels;
    for (const auto& t : test) labels.push_back(t.label);
    truth.insert(truth.end(), labels.begin(), labels.end());
    std::cout << "\n==== fold " << f + 1 << " of " << a.folds << ": train " << train.size()
              << " windows, test " << test.size() << "\n";

    bcm::evaluation::NearestClassMean ncm;
    ncm.Fit(train, K);
    const auto ncm_fold = ncm.Predict(test);
    ncm_pred.insert(ncm_pred.end(), ncm_fold.begin(), ncm_fold.end());
    fold_accuracy[2].push_back(
        bcm::evaluation::ComputeClassificationMetrics(labels, ncm_fold, class_names).accuracy);
    std::cout << "nearest class mean: test accuracy " << fold_accuracy[2].back() << "\n";

    for (int k = 0; k < 2; ++k) {
      BodyNetworkConfig config;
      config.kind = kinds[k];
      config.width = a.width;
      config.layers = a.layers;
      config.growing_units.assign(a.layers, a.units);
      config.num_classes = K;
      BodyNetwork net(config);
      net.InitializeRandom(a.seed + f);
      BodyTrainerOptions fold_options = options;
      fold_options.seed = a.seed + f;
      std::cout << "== " << ToString(kinds[k]) << " fold " << f + 1 << "\n";
      start = std::chrono::steady_clock::now();
      const auto summary =
          TrainBodyNetwork(fold_options, train, &net, [](const BodyEpochRecord& r) {
            std::cout << "epoch " << r.epoch << " loss " << r.train_loss << " train acc "
                      << r.train_accuracy << " val acc " << r.validation_accuracy << "\n";
          });
      const double seconds = Seconds(start);
      train_seconds[k] += seconds;
      const auto predicted = PredictBodyClasses(net, test);
      pred[k].insert(pred[k].end(), predicted.begin(), predicted.end());
      fold_accuracy[k].push_back(
          bcm::evaluation::ComputeClassificationMetrics(labels, predicted, class_names).accuracy);
      std::cout << summary.BriefReport() << "\ntraining time " << seconds << " s, "
                << net.NumParameters() << " parameters; test accuracy " << fold_accuracy[k].back()
                << "\n";
      curves.push_back({std::string(ToString(kinds[k])) + "_fold" + std::to_string(f + 1),
                        kinds[k] == BodyNetworkKind::kGruDhn,
                        summary.epochs});
    }
  }

  const auto ncm_metrics =
      bcm::evaluation::ComputeClassificationMetrics(truth, ncm_pred, class_names);
  const auto gru_metrics =
      bcm::evaluation::ComputeClassificationMetrics(truth, pred[0], class_names);
  const auto dhn_metrics =
      bcm::evaluation::ComputeClassificationMetrics(truth, pred[1], class_names);
  std::cout << "\n== pooled over the " << a.folds << " folds\n-- nearest class mean\n"
            << ncm_metrics.ToTable() << "-- dhn (training " << train_seconds[1] << " s)\n"
            << dhn_metrics.ToTable() << "-- gru_dhn (training " << train_seconds[0] << " s)\n"
            << gru_metrics.ToTable();
  const auto list = [](const std::vector<double>& v) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + Format(v[i], 6);
    return out + "]";
  };
  std::cout << "{\"protocol\":\"simulated\",\"folds\":" << a.folds << ",\"people\":" << a.people
            << ",\"windows\":" << samples.size()
            << ",\"gru_dhn\":{\"accuracy\":" << Format(gru_metrics.accuracy, 6)
            << ",\"fold_accuracy\":" << list(fold_accuracy[0])
            << ",\"training_s\":" << Format(train_seconds[0], 2)
            << ",\"metrics\":" << gru_metrics.ToJson()
            << "},\"dhn\":{\"accuracy\":" << Format(dhn_metrics.accuracy, 6)
            << ",\"fold_accuracy\":" << list(fold_accuracy[1])
            << ",\"training_s\":" << Format(train_seconds[1], 2)
            << ",\"metrics\":" << dhn_metrics.ToJson()
            << "},\"nearest_class_mean\":{\"accuracy\":" << Format(ncm_metrics.accuracy, 6)
            << ",\"fold_accuracy\":" << list(fold_accuracy[2]) << "}}\n";
  if (!a.csv.empty()) WriteCurveCsv(curves, a.csv);
  if (!a.png.empty()) {
    WriteCurvePng(curves,
                  "simulated stand / sit / pick up, " + std::to_string(a.folds) +
                      "-fold cross-validation by person",
                  a.png);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Body behavior on UTKinect: GRU-DHN vs DHN vs nearest class mean"};
  Args a;
  app.add_option("--data", a.data, "UTKinect folder (joints files + actionLabel.txt)");
  app.add_option("--protocol", a.protocol, "body-3 or all-10");
  app.add_option("--train", a.train, "training subjects, comma separated");
  app.add_option("--test", a.test, "test subjects, comma separated");
  app.add_option("--width", a.width, "pass units m");
  app.add_option("--layers", a.layers, "layers L");
  app.add_option("--units", a.units, "starting growing units n per layer");
  app.add_option("--max-units", a.max_units, "maximum growing units per layer");
  app.add_option("--epochs", a.epochs, "maximum epochs");
  app.add_option("--phases", a.phases, "training resampling phases (augmentation)");
  app.add_option("--seed", a.seed, "seed of initialisation, split, shuffling, augmentation");
  app.add_option("--lr", a.learning_rate, "Adam learning rate");
  app.add_option("--patience", a.patience, "early stopping patience, epochs");
  app.add_option("--out", a.out, "save the GRU-DHN model here");
  app.add_option("--csv",
                 a.csv,
                 "per-epoch validation accuracy of both networks (--simulated: "
                 "curve,epoch,train_loss,train_accuracy,validation_loss,validation_accuracy)");
  app.add_option("--png", a.png, "training-curve figure: validation accuracy and loss per epoch");
  app.add_flag(
      "--simulated", a.simulated, "simulated 3-class data, k-fold cross-validation by person");
  app.add_option("--sim-scale", a.sim_scale, "--simulated: fraction of the Table 2 window counts");
  app.add_option("--people", a.people, "--simulated: simulated people");
  app.add_option("--folds", a.folds, "--simulated: cross-validation folds");
  app.add_flag("--benchmark", a.benchmark, "time the 10 x 128 GRU-DHN on one window and exit");
  CLI11_PARSE(app, argc, argv);
  try {
    if (a.benchmark) return Benchmark();
    if (a.simulated) return RunSimulated(a);
    return Run(a);
  } catch (const bcm::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
