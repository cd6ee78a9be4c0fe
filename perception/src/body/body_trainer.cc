#include "bcm/perception/body/body_trainer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"

namespace bcm::perception {
namespace {

std::vector<Eigen::MatrixXd*> Tensors(BodyNetworkParams* p) {
  std::vector<Eigen::MatrixXd*> out;
  BodyNetworkParams::ForEach(
      *p, "", [&](const std::string&, Eigen::MatrixXd& t) { out.push_back(&t); });
  return out;
}

std::vector<bool> IsWeight(const BodyNetworkParams& p) {
  std::vector<bool> out;
  BodyNetworkParams::ForEach(p, "", [&](const std::string& name, const Eigen::MatrixXd&) {
    const auto dot = name.rfind('.');
    const std::string last = dot == std::string::npos ? name : name.substr(dot + 1);
    out.push_back(last[0] != 'b');
  });
  return out;
}

// D x (T * B) time-major batch of the given samples.
void AssembleBatch(const std::vector<BodySample>& samples,
                   const std::vector<int>& indices,
                   std::size_t begin,
                   std::size_t end,
                   int frames_per_window,
                   const BodyAugmentation* augmentation,
                   BodyRandom* rng,
                   Eigen::MatrixXd* batch,
                   std::vector<int>* labels) {
  const int B = static_cast<int>(end - begin);
  const Eigen::Index D = samples[indices[begin]].window.rows();
  batch->resize(D, static_cast<Eigen::Index>(frames_per_window) * B);
  labels->resize(B);
  Eigen::MatrixXd window;
  for (int b = 0; b < B; ++b) {
    const BodySample& s = samples[indices[begin + b]];
    window = s.window;
    if (augmentation) AugmentBodyWindow(*augmentation, rng, &window);
    for (int t = 0; t < frames_per_window; ++t) batch->col(t * B + b) = window.col(t);
    (*labels)[b] = s.label;
  }
}

void Evaluate(const BodyNetwork& net,
              const std::vector<BodySample>& samples,
              const std::vector<int>& indices,
              double* loss,
              double* accuracy) {
  *loss = 0.0;
  *accuracy = 0.0;
  if (indices.empty()) return;
  BodyNetwork::Workspace ws;
  Eigen::MatrixXd batch;
  std::vector<int> labels;
  const std::size_t chunk = 256;
  int correct = 0;
  for (std::size_t begin = 0; begin < indices.size(); begin += chunk) {
    const std::size_t end = std::min(indices.size(), begin + chunk);
    AssembleBatch(samples,
                  indices,
                  begin,
                  end,
                  net.config().window_frames,
                  nullptr,
                  nullptr,
                  &batch,
                  &labels);
    net.Forward(batch, &ws);
    for (std::size_t b = 0; b < labels.size(); ++b) {
      Eigen::Index best = 0;
      ws.probabilities.col(b).maxCoeff(&best);
      if (best == labels[b]) ++correct;
      *loss -= std::log(std::max(ws.probabilities(labels[b], b), 1e-300));
    }
  }
  *loss /= indices.size();
  *accuracy = static_cast<double>(correct) / indices.size();
}

void ValidateSamples(const std::vector<BodySample>& samples, const BodyNetworkConfig& c) {
  if (samples.empty()) throw InputError("TrainBodyNetwork: empty training set (no samples)");
  std::vector<int> per_class(c.num_classes, 0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const BodySample& s = samples[i];
    std::ostringstream where;
    where << "TrainBodyNetwork: sample " << i << ": ";
    if (s.window.rows() != c.frame_features || s.window.cols() != c.window_frames) {
      where << "window is " << s.window.rows() << " x " << s.window.cols() << ", the network takes "
            << c.frame_features << " features x " << c.window_frames << " frames";
      throw InputError(where.str());
    }
    if (!s.window.allFinite()) {
      where << "window has a non-finite value (NaN or inf)";
      throw InputError(where.str());
    }
    if (s.label < 0 || s.label >= c.num_classes) {
      where << "label " << s.label << " is not in [0, " << c.num_classes << ")";
      throw InputError(where.str());
    }
    ++per_class[s.label];
  }
  for (int k = 0; k < c.num_classes; ++k) {
    if (per_class[k] == 0) {
      throw InputError("TrainBodyNetwork: class " + std::to_string(k) +
                       " has no samples (every class needs at least one)");
    }
  }
}

// A Fisher-Yates shuffle of `order` drawing from `rng` (the order of the
// draws is part of the reproducibility of a training run).
void Shuffle(BodyRandom* rng, std::vector<int>* order) {
  for (std::size_t i = order->size(); i > 1; --i)
    std::swap((*order)[i - 1], (*order)[rng->Index(static_cast<int>(i))]);
}

// Splits the samples into training and validation sets by groups (the
// samples of one group, e.g. one recording, stay together; group < 0 is a
// group of its own): the groups are shuffled and filled into validation up
// to validation_fraction of the samples. Both sets sorted.
void SplitByGroups(const std::vector<BodySample>& samples,
                   double validation_fraction,
                   BodyRandom* rng,
                   std::vector<int>* train,
                   std::vector<int>* validation) {
  std::vector<int> group_ids;
  std::vector<std::vector<int>> groups;
  std::vector<int> lone;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].group < 0) {
      groups.push_back({static_cast<int>(i)});
      continue;
    }
    auto it = std::find(group_ids.begin(), group_ids.end(), samples[i].group);
    if (it == group_ids.end()) {
      group_ids.push_back(samples[i].group);
      lone.push_back(static_cast<int>(groups.size()));
      groups.push_back({static_cast<int>(i)});
    } else {
      groups[lone[it - group_ids.begin()]].push_back(static_cast<int>(i));
    }
  }
  std::vector<int> order(groups.size());
  std::iota(order.begin(), order.end(), 0);
  Shuffle(rng, &order);
  const double target = validation_fraction * samples.size();
  for (int g : order) {
    auto& dst = validation->size() + groups[g].size() <= target + 0.5 ? *validation : *train;
    dst.insert(dst.end(), groups[g].begin(), groups[g].end());
  }
  std::sort(train->begin(), train->end());
  std::sort(validation->begin(), validation->end());
}

void CheckEveryClassInTraining(const std::vector<BodySample>& samples,
                               const std::vector<int>& train,
                               int num_classes) {
  std::vector<int> per_class(num_classes, 0);
  for (int i : train) ++per_class[samples[i].label];
  for (int k = 0; k < num_classes; ++k) {
    if (per_class[k] == 0) {
      throw InputError("TrainBodyNetwork: class " + std::to_string(k) +
                       " has no samples left for training after the validation split "
                       "(lower validation_fraction or add samples)");
    }
  }
}

// The optimiser state and the buffers reused by every batch.
struct TrainingState {
  explicit TrainingState(const BodyNetworkParams& params)
      : m1(ZeroLike(params)), m2(ZeroLike(params)), grad(ZeroLike(params)) {}
  BodyNetworkParams m1;  // Adam first moments
  BodyNetworkParams m2;  // Adam second moments
  BodyNetworkParams grad;
  long long step = 0;
  BodyNetwork::Workspace ws;
  Eigen::MatrixXd batch;
  std::vector<int> labels;
};

// One Adam step with decoupled weight decay (biases are not decayed) on the
// gradient in state->grad.
void AdamStep(const BodyTrainerOptions& options, BodyNetwork* network, TrainingState* state) {
  ++state->step;
  const double c1 = 1.0 - std::pow(options.beta1, static_cast<double>(state->step));
  const double c2 = 1.0 - std::pow(options.beta2, static_cast<double>(state->step));
  auto p = Tensors(&network->mutable_params());
  auto g = Tensors(&state->grad);
  auto a = Tensors(&state->m1);
  auto v = Tensors(&state->m2);
  const std::vector<bool> weight = IsWeight(network->params());
  for (std::size_t k = 0; k < p.size(); ++k) {
    a[k]->array() = options.beta1 * a[k]->array() + (1.0 - options.beta1) * g[k]->array();
    v[k]->array() = options.beta2 * v[k]->array() + (1.0 - options.beta2) * g[k]->array().square();
    if (weight[k] && options.weight_decay > 0.0)
      p[k]->array() *= 1.0 - options.learning_rate * options.weight_decay;
    p[k]->array() -= options.learning_rate * (a[k]->array() / c1) /
                     ((v[k]->array() / c2).sqrt() + options.epsilon);
  }
}

// One pass over the training set in a fresh random order (`order` is
// shuffled in place); fills the training loss and accuracy of `record`.
void TrainOneEpoch(const BodyTrainerOptions& options,
                   const std::vector<BodySample>& samples,
                   BodyRandom* rng,
                   std::vector<int>* order,
                   BodyNetwork* network,
                   TrainingState* state,
                   BodyEpochRecord* record) {
  Shuffle(rng, order);
  double loss_sum = 0.0;
  int correct = 0;
  for (std::size_t begin = 0; begin < order->size(); begin += options.batch_size) {
    const std::size_t end = std::min(order->size(), begin + options.batch_size);
    AssembleBatch(samples,
                  *order,
                  begin,
                  end,
                  network->config().window_frames,
                  options.augment ? &options.augmentation : nullptr,
                  rng,
                  &state->batch,
                  &state->labels);
    network->Forward(state->batch, &state->ws);
    for (std::size_t b = 0; b < state->labels.size(); ++b) {
      Eigen::Index top = 0;
      state->ws.probabilities.col(b).maxCoeff(&top);
      if (top == state->labels[b]) ++correct;
    }
    BodyNetworkParams::ForEach(
        state->grad, "", [](const std::string&, Eigen::MatrixXd& t) { t.setZero(); });
    loss_sum += network->Backward(&state->ws, state->labels, &state->grad) * state->labels.size();
    AdamStep(options, network, state);
  }
  record->train_loss = loss_sum / order->size();
  record->train_accuracy = static_cast<double>(correct) / order->size();
}

// Keeps the best network so far (highest validation accuracy, then lowest
// validation loss; without validation data the latest) and counts the
// epochs since it for early stopping.
class BestNetworkKeeper {
 public:
  BestNetworkKeeper(const BodyNetwork& network, bool use_validation)
      : best_(network), use_validation_(use_validation) {}

  // Returns true when `patience` epochs in a row did not improve.
  bool Update(const BodyEpochRecord& record,
              const BodyNetwork& network,
              int patience,
              BodyTrainingSummary* summary) {
    bool improved = !use_validation_;
    if (use_validation_) {
      improved =
          record.validation_accuracy > best_accuracy_ ||
          (record.validation_accuracy == best_accuracy_ && record.validation_loss < best_loss_);
    }
    if (improved) {
      best_ = network;
      best_accuracy_ = record.validation_accuracy;
      best_loss_ = record.validation_loss;
      summary->best_epoch = record.epoch;
      since_best_ = 0;
      return false;
    }
    return ++since_best_ >= patience;
  }

  // A grown network deserves a fresh patience.
  void RestartPatience() { since_best_ = 0; }

  const BodyNetwork& best() const { return best_; }

 private:
  BodyNetwork best_;
  bool use_validation_;
  double best_accuracy_ = -1.0;
  double best_loss_ = 0.0;
  int since_best_ = 0;
};

// The growth decision after an epoch: each still growing layer whose newest
// units' gates are open on average (mean > gate_threshold) gets growth.step
// more units, up to max_units; the others stop growing. Each decision is
// logged in summary->growth. Returns true if any layer grew.
bool GrowOpenLayers(const BodyTrainerOptions& options,
                    int epoch,
                    BodyRandom* rng,
                    BodyNetwork* network,
                    TrainingState* state,
                    std::vector<bool>* growing,
                    std::vector<int>* newest,
                    BodyTrainingSummary* summary) {
  bool grew = false;
  for (int l = 0; l < static_cast<int>(growing->size()); ++l) {
    if (!(*growing)[l]) continue;
    const Eigen::VectorXd gates = network->GrowingGates(l);
    const int n = static_cast<int>(gates.size());
    const double mean = gates.tail((*newest)[l]).mean();
    std::ostringstream line;
    line << "epoch " << epoch << " layer " << l << ": newest " << (*newest)[l] << " gates mean "
         << mean;
    const int room = options.growth.max_units - n;
    if (mean > options.growth.gate_threshold && room > 0) {
      const int added = std::min(options.growth.step, room);
      network->GrowUnits(l, added, rng->Next(), {&state->m1, &state->m2});
      (*newest)[l] = added;
      grew = true;
      line << " > " << options.growth.gate_threshold << ": n " << n << " -> " << n + added;
    } else {
      (*growing)[l] = false;
      line << (room > 0 ? " <= threshold" : " at max_units") << ": stop at n " << n;
    }
    summary->growth.push_back(line.str());
  }
  return grew;
}

}  // namespace

bool BodyTrainerOptions::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.AtLeast("max_epochs", max_epochs, 1);
  check.AtLeast("batch_size", batch_size, 1);
  check.Positive("learning_rate", learning_rate);
  check.InRightOpenRange("beta1", beta1, 0.0, 1.0, "[0, 1)");
  check.InRightOpenRange("beta2", beta2, 0.0, 1.0, "[0, 1)");
  check.Positive("epsilon", epsilon);
  check.NonNegative("weight_decay", weight_decay);
  check.InRange("validation_fraction", validation_fraction, 0.0, 0.9, "[0, 0.9]");
  check.AtLeast("patience", patience, 1);
  check.Nested(augmentation, "augmentation.");
  check.AtLeast("growth.every_epochs", growth.every_epochs, 1);
  check.AtLeast("growth.step", growth.step, 1);
  check.AtLeast("growth.max_units", growth.max_units, 1);
  check.InOpenRange("growth.gate_threshold", growth.gate_threshold, 0.0, 1.0, "(0, 1)");
  return check.ok();
}

std::string BodyTrainingSummary::BriefReport() const {
  std::ostringstream os;
  os << "train " << train_samples << " windows, validation " << validation_samples << ", "
     << epochs.size() << " epochs" << (early_stopped ? " (early stop)" : "") << ", best epoch "
     << best_epoch;
  if (best_epoch >= 1 && best_epoch <= static_cast<int>(epochs.size())) {
    const auto& e = epochs[best_epoch - 1];
    os << " (train loss " << e.train_loss << ", validation accuracy " << e.validation_accuracy
       << ")";
  }
  if (!growing_units.empty()) {
    os << ", growing units";
    for (int n : growing_units) os << ' ' << n;
  }
  return os.str();
}

BodyTrainingSummary TrainBodyNetwork(const BodyTrainerOptions& options,
                                     const std::vector<BodySample>& samples,
                                     BodyNetwork* network,
                                     const std::function<void(const BodyEpochRecord&)>& progress) {
  ThrowIfInvalid<std::invalid_argument>(options, "BodyTrainerOptions: ");
  const BodyNetworkConfig& start = network->config();
  ValidateSamples(samples, start);
  BodyRandom rng(options.seed);

  std::vector<int> train, validation;
  SplitByGroups(samples, options.validation_fraction, &rng, &train, &validation);
  CheckEveryClassInTraining(samples, train, start.num_classes);

  BodyTrainingSummary summary;
  summary.train_samples = static_cast<int>(train.size());
  summary.validation_samples = static_cast<int>(validation.size());

  const bool dhn_kind = start.kind != BodyNetworkKind::kHighway;
  const bool grow = options.growth.enabled && dhn_kind;
  std::vector<bool> growing(start.layers, grow);
  std::vector<int> newest(start.layers, 0);
  for (int l = 0; l < start.layers && dhn_kind; ++l) newest[l] = start.growing_units[l];

  TrainingState state(network->params());
  BestNetworkKeeper keeper(*network, !validation.empty());
  const BodyNetwork before = *network;
  std::vector<int> order = train;
  for (int epoch = 1; epoch <= options.max_epochs; ++epoch) {
    BodyEpochRecord record;
    record.epoch = epoch;
    TrainOneEpoch(options, samples, &rng, &order, network, &state, &record);
    Evaluate(*network, samples, validation, &record.validation_loss, &record.validation_accuracy);
    // A diverged training (a step too large: the weights overflow to inf
    // and NaN) is refused, not returned as a model (a learning rate of
    // 1e300 "validated" at accuracy 1 and saved NaN weights).
    if (!std::isfinite(record.train_loss) || !std::isfinite(record.validation_loss)) {
      *network = before;
      throw InputError("TrainBodyNetwork: the training diverged at epoch " + std::to_string(epoch) +
                       " (train loss " + FormatNumber(record.train_loss) + ", validation loss " +
                       FormatNumber(record.validation_loss) + "): learning_rate " +
                       FormatNumber(options.learning_rate) +
                       " is too large for these samples; the network is left as it was");
    }
    record.growing_units = network->config().growing_units;
    summary.epochs.push_back(record);
    if (progress) progress(record);

    if (keeper.Update(record, *network, options.patience, &summary)) {
      summary.early_stopped = true;
      break;
    }
    if (grow && epoch % options.growth.every_epochs == 0 && epoch < options.max_epochs &&
        GrowOpenLayers(options, epoch, &rng, network, &state, &growing, &newest, &summary)) {
      state.grad = ZeroLike(network->params());
      keeper.RestartPatience();
    }
  }
  *network = keeper.best();
  summary.growing_units = network->config().growing_units;
  return summary;
}

Eigen::MatrixXd PredictBodyProbabilities(const BodyNetwork& network,
                                         const std::vector<BodySample>& samples) {
  Eigen::MatrixXd out(network.config().num_classes, static_cast<Eigen::Index>(samples.size()));
  if (samples.empty()) return out;
  std::vector<int> indices(samples.size());
  std::iota(indices.begin(), indices.end(), 0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].window.rows() != network.config().frame_features ||
        samples[i].window.cols() != network.config().window_frames) {
      throw InputError("PredictBodyProbabilities: sample " + std::to_string(i) + " window is " +
                       std::to_string(samples[i].window.rows()) + " x " +
                       std::to_string(samples[i].window.cols()) + ", the network takes " +
                       std::to_string(network.config().frame_features) + " x " +
                       std::to_string(network.config().window_frames));
    }
  }
  BodyNetwork::Workspace ws;
  Eigen::MatrixXd batch;
  std::vector<int> labels;
  const std::size_t chunk = 256;
  for (std::size_t begin = 0; begin < indices.size(); begin += chunk) {
    const std::size_t end = std::min(indices.size(), begin + chunk);
    AssembleBatch(samples,
                  indices,
                  begin,
                  end,
                  network.config().window_frames,
                  nullptr,
                  nullptr,
                  &batch,
                  &labels);
    network.Forward(batch, &ws);
    out.middleCols(begin, end - begin) = ws.probabilities;
  }
  return out;
}

std::vector<int> PredictBodyClasses(const BodyNetwork& network,
                                    const std::vector<BodySample>& samples) {
  const Eigen::MatrixXd p = PredictBodyProbabilities(network, samples);
  std::vector<int> out(samples.size());
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    Eigen::Index top = 0;
    p.col(i).maxCoeff(&top);
    out[i] = static_cast<int>(top);
  }
  return out;
}

}  // namespace bcm::perception
