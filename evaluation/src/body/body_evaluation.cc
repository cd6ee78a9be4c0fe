#include "bcm/evaluation/body/body_evaluation.h"

#include <cstdio>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string Number(double v) { return FormatNumber(v); }

}  // namespace

ClassificationMetrics ComputeClassificationMetrics(const std::vector<int>& truth,
                                                   const std::vector<int>& predicted,
                                                   const std::vector<std::string>& class_names) {
  const int K = static_cast<int>(class_names.size());
  if (K < 2) throw InputError("ComputeClassificationMetrics: need at least 2 classes");
  if (truth.size() != predicted.size()) {
    throw InputError("ComputeClassificationMetrics: " + std::to_string(truth.size()) +
                     " true labels but " + std::to_string(predicted.size()) + " predictions");
  }
  if (truth.empty()) throw InputError("ComputeClassificationMetrics: no windows");
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0 || truth[i] >= K || predicted[i] < 0 || predicted[i] >= K) {
      throw InputError("ComputeClassificationMetrics: window " + std::to_string(i) + " has true " +
                       std::to_string(truth[i]) + ", predicted " + std::to_string(predicted[i]) +
                       ", not in [0, " + std::to_string(K) + ")");
    }
  }
  ClassificationMetrics m;
  m.class_names = class_names;
  m.confusion = Eigen::MatrixXi::Zero(K, K);
  for (std::size_t i = 0; i < truth.size(); ++i) ++m.confusion(truth[i], predicted[i]);
  m.windows = static_cast<int>(truth.size());
  m.accuracy = static_cast<double>(m.confusion.trace()) / m.windows;
  for (int k = 0; k < K; ++k) {
    const int tp = m.confusion(k, k);
    const int predicted_k = m.confusion.col(k).sum();
    const int actual_k = m.confusion.row(k).sum();
    const double p = predicted_k > 0 ? static_cast<double>(tp) / predicted_k : 0.0;
    const double r = actual_k > 0 ? static_cast<double>(tp) / actual_k : 0.0;
    m.precision.push_back(p);
    m.recall.push_back(r);
    m.f1.push_back(p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0);
    m.support.push_back(actual_k);
  }
  return m;
}

std::string ClassificationMetrics::ToJson() const {
  std::ostringstream os;
  os << "{\"accuracy\":" << Number(accuracy) << ",\"per_class\":{";
  for (std::size_t k = 0; k < class_names.size(); ++k) {
    os << (k ? "," : "") << JsonString(class_names[k]) << ":{\"precision\":" << Number(precision[k])
       << ",\"recall\":" << Number(recall[k]) << ",\"f1\":" << Number(f1[k])
       << ",\"support\":" << support[k] << "}";
  }
  os << "},\"confusion\":[";
  for (Eigen::Index i = 0; i < confusion.rows(); ++i) {
    os << (i ? "," : "") << "[";
    for (Eigen::Index j = 0; j < confusion.cols(); ++j) os << (j ? "," : "") << confusion(i, j);
    os << "]";
  }
  os << "],\"windows\":" << windows << "}";
  return os.str();
}

std::string ClassificationMetrics::ToTable() const {
  std::ostringstream os;
  os << std::left << std::setw(12) << "true\\pred";
  for (const auto& n : class_names) os << std::setw(11) << n.substr(0, 10);
  os << std::setw(10) << "recall" << std::setw(10) << "precision"
     << "f1\n";
  for (std::size_t i = 0; i < class_names.size(); ++i) {
    os << std::setw(12) << class_names[i].substr(0, 11);
    for (std::size_t j = 0; j < class_names.size(); ++j) os << std::setw(11) << confusion(i, j);
    os << std::setw(10) << Number(recall[i]) << std::setw(10) << Number(precision[i])
       << Number(f1[i]) << "\n";
  }
  os << "accuracy " << Number(accuracy) << " over " << windows << " windows\n";
  return os.str();
}

void NearestClassMean::Fit(const std::vector<perception::BodySample>& samples, int num_classes) {
  if (samples.empty()) throw InputError("NearestClassMean::Fit: no samples");
  if (num_classes < 2) throw InputError("NearestClassMean::Fit: need at least 2 classes");
  const Eigen::Index rows = samples[0].window.rows(), cols = samples[0].window.cols();
  std::vector<Eigen::MatrixXd> sums(num_classes, Eigen::MatrixXd::Zero(rows, cols));
  std::vector<int> counts(num_classes, 0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const perception::BodySample& s = samples[i];
    if (s.window.rows() != rows || s.window.cols() != cols) {
      throw InputError("NearestClassMean::Fit: sample " + std::to_string(i) + " is " +
                       std::to_string(s.window.rows()) + " x " + std::to_string(s.window.cols()) +
                       ", sample 0 is " + std::to_string(rows) + " x " + std::to_string(cols));
    }
    if (s.label < 0 || s.label >= num_classes) {
      throw InputError("NearestClassMean::Fit: sample " + std::to_string(i) + " label " +
                       std::to_string(s.label) + " not in [0, " + std::to_string(num_classes) +
                       ")");
    }
    sums[s.label] += s.window;
    ++counts[s.label];
  }
  for (int k = 0; k < num_classes; ++k) {
    if (counts[k] == 0) {
      throw InputError("NearestClassMean::Fit: class " + std::to_string(k) + " has no samples");
    }
    sums[k] /= counts[k];
  }
  means_ = std::move(sums);
}

int NearestClassMean::Predict(const Eigen::MatrixXd& window) const {
  if (means_.empty()) throw InputError("NearestClassMean::Predict: Fit was not called");
  if (window.rows() != means_[0].rows() || window.cols() != means_[0].cols()) {
    throw InputError("NearestClassMean::Predict: window is " + std::to_string(window.rows()) +
                     " x " + std::to_string(window.cols()) + ", the means are " +
                     std::to_string(means_[0].rows()) + " x " + std::to_string(means_[0].cols()));
  }
  int best = 0;
  double best_d = (window - means_[0]).squaredNorm();
  for (std::size_t k = 1; k < means_.size(); ++k) {
    const double d = (window - means_[k]).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

std::vector<int> NearestClassMean::Predict(
    const std::vector<perception::BodySample>& samples) const {
  std::vector<int> out;
  out.reserve(samples.size());
  for (const perception::BodySample& s : samples) out.push_back(Predict(s.window));
  return out;
}

bool UtkinectWindowOptions::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "})
      .Nested(projector, "projector.")
      .AtLeast("window_frames", window_frames, 1)
      .AtLeast("phases", phases, 1)
      .ok();
}

std::string UtkinectWindowSummary::BriefReport() const {
  std::ostringstream os;
  os << sequences << " sequences, " << frames << " frames, " << windows << " windows (per class";
  for (int n : per_class) os << ' ' << n;
  os << "); skipped: " << outside << " outside the intervals, " << ambiguous << " ambiguous, "
     << not_normalisable << " not normalisable";
  return os.str();
}

std::vector<int> LabelledBodyWindows::Labels() const {
  std::vector<int> out;
  out.reserve(samples.size());
  for (const auto& s : samples) out.push_back(s.label);
  return out;
}

LabelledBodyWindows MakeUtkinectWindows(const UtkinectDataset& data,
                                        UtkinectProtocol protocol,
                                        const UtkinectWindowOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "UtkinectWindowOptions: ");
  const std::vector<UtkinectAction> actions = ProtocolActions(protocol);
  LabelledBodyWindows out;
  for (UtkinectAction a : actions) out.class_names.emplace_back(ToString(a));
  out.summary.per_class.assign(actions.size(), 0);
  const KinectProjector projector(options.projector);
  const int T = options.window_frames;
  std::vector<perception::Skeleton2D> window(T);
  Eigen::MatrixXd encoded;
  for (std::size_t s = 0; s < data.sequences.size(); ++s) {
    const UtkinectSequence& seq = data.sequences[s];
    ++out.summary.sequences;
    if (seq.skeletons.frames.empty()) continue;
    const double t0 = seq.skeletons.frames.front().t_s;
    for (int phase = 0; phase < options.phases; ++phase) {
      Skeleton3DSequence shifted;
      shifted.source = seq.skeletons.source;
      shifted.rate_hz = seq.skeletons.rate_hz;
      const double start = t0 + phase / (options.projector.resample.rate_hz * options.phases);
      for (const Skeleton3D& f : seq.skeletons.frames)
        if (f.t_s >= start - 1e-9) shifted.frames.push_back(f);
      const std::vector<StampedSkeleton2D> frames = projector.ProjectSequence(shifted);
      out.summary.frames += static_cast<int>(frames.size());
      for (int i = 0; i + T <= static_cast<int>(frames.size()); ++i) {
        int label = -1, matches = 0;
        for (std::size_t k = 0; k < actions.size(); ++k) {
          const UtkinectInterval* interval = seq.Find(actions[k]);
          if (!interval) continue;
          if (interval->Contains(frames[i].t_s) && interval->Contains(frames[i + T - 1].t_s)) {
            label = static_cast<int>(k);
            ++matches;
          }
        }
        if (matches == 0) {
          ++out.summary.outside;
          continue;
        }
        if (matches > 1) {
          ++out.summary.ambiguous;
          continue;
        }
        for (int t = 0; t < T; ++t) window[t] = frames[i + t].skeleton;
        if (!perception::EncodeBodyWindow(window, &encoded)) {
          ++out.summary.not_normalisable;
          continue;
        }
        perception::BodySample sample;
        sample.window = encoded;
        sample.label = label;
        sample.group = static_cast<int>(s) * kNumUtkinectActions + static_cast<int>(actions[label]);
        out.samples.push_back(std::move(sample));
        std::ostringstream source;
        source << seq.name() << " t=" << std::fixed << std::setprecision(2) << frames[i].t_s
               << "s phase " << phase;
        out.sources.push_back(source.str());
        ++out.summary.per_class[label];
        ++out.summary.windows;
      }
    }
  }
  return out;
}

}  // namespace bcm::evaluation
