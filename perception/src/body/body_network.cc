#include "bcm/perception/body/body_network.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"

namespace bcm::perception {
namespace {

constexpr std::string_view kKindNames[] = {"gru_dhn", "dhn", "highway"};
constexpr std::string_view kMagic = "bcm-body-model";
constexpr int kFormatVersion = 1;

bool EndsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The last component of a tensor name ("layer0.gru1.w_x" -> "w_x").
std::string LastComponent(const std::string& name) {
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

bool IsBias(const std::string& name) { return LastComponent(name)[0] == 'b'; }

void FillUniform(Eigen::MatrixXd* m, double bound, BodyRandom* rng) {
  for (Eigen::Index j = 0; j < m->cols(); ++j)
    for (Eigen::Index i = 0; i < m->rows(); ++i) (*m)(i, j) = rng->Uniform(-bound, bound);
}

// `m` has `blocks` equal row blocks; each gets `added` rows, random within
// +-bound when rng is given, else zero.
void GrowRowBlocks(Eigen::MatrixXd* m, int blocks, int added, double bound, BodyRandom* rng) {
  const Eigen::Index old_rows = m->rows() / blocks;
  Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(blocks * (old_rows + added), m->cols());
  for (int k = 0; k < blocks; ++k) {
    grown.middleRows(k * (old_rows + added), old_rows) = m->middleRows(k * old_rows, old_rows);
    if (rng) {
      Eigen::MatrixXd fresh(added, m->cols());
      FillUniform(&fresh, bound, rng);
      grown.middleRows(k * (old_rows + added) + old_rows, added) = fresh;
    }
  }
  *m = std::move(grown);
}

void GrowCols(Eigen::MatrixXd* m, int added) {
  Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(m->rows(), m->cols() + added);
  grown.leftCols(m->cols()) = *m;
  *m = std::move(grown);
}

void Softmax(const Eigen::MatrixXd& logits, Eigen::MatrixXd* p) {
  p->resize(logits.rows(), logits.cols());
  for (Eigen::Index b = 0; b < logits.cols(); ++b) {
    const double top = logits.col(b).maxCoeff();
    p->col(b) = (logits.col(b).array() - top).exp().matrix();
    p->col(b) /= p->col(b).sum();
  }
}

bool IsDhnKind(BodyNetworkKind k) { return k != BodyNetworkKind::kHighway; }

}  // namespace

std::string_view ToString(BodyNetworkKind kind) { return kKindNames[static_cast<int>(kind)]; }

BodyNetworkKind BodyNetworkKindFromString(std::string_view name) {
  for (int i = 0; i < 3; ++i)
    if (kKindNames[i] == name) return static_cast<BodyNetworkKind>(i);
  throw InputError("unknown body network kind '" + std::string(name) +
                   "' (known: gru_dhn, dhn, highway)");
}

bool BodyNetworkConfig::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.AtLeast("window_frames", window_frames, 1);
  check.AtLeast("frame_features", frame_features, 1);
  check.AtLeast("width", width, 1);
  check.AtLeast("layers", layers, 1);
  check.AtLeast("num_classes", num_classes, 2);
  check.Require(!IsDhnKind(kind) || static_cast<int>(growing_units.size()) == layers,
                "growing_units has " + FormatNumber(growing_units.size()) +
                    " values, must have one per layer (" + FormatNumber(layers) + ") for kind " +
                    FormatNumber(ToString(kind)));
  check.Require(IsDhnKind(kind) || growing_units.empty(),
                "growing_units must be empty for kind highway (has " +
                    FormatNumber(growing_units.size()) + ")");
  for (std::size_t l = 0; l < growing_units.size(); ++l) {
    check.AtLeast("growing_units[" + std::to_string(l) + "]", growing_units[l], 1);
  }
  return check.ok();
}

bool BodyNetworkConfig::operator==(const BodyNetworkConfig& o) const {
  return kind == o.kind && window_frames == o.window_frames && frame_features == o.frame_features &&
         width == o.width && layers == o.layers && growing_units == o.growing_units &&
         num_classes == o.num_classes;
}

BodyNetwork::BodyNetwork(const BodyNetworkConfig& config) : config_(config) {
  ThrowIfInvalid<std::invalid_argument>(config, "BodyNetworkConfig: ");
  const int m = config.width;
  const int in = config.kind == BodyNetworkKind::kGruDhn
                     ? config.frame_features
                     : config.frame_features * config.window_frames;
  params_.w_in = Eigen::MatrixXd::Zero(m, in);
  params_.b_in = Eigen::MatrixXd::Zero(m, 1);
  for (int l = 0; l < config.layers; ++l) {
    switch (config.kind) {
      case BodyNetworkKind::kHighway: {
        HighwayParams p;
        p.w_h = p.w_t = Eigen::MatrixXd::Zero(m, m);
        p.b_h = p.b_t = Eigen::MatrixXd::Zero(m, 1);
        params_.highway.push_back(p);
        break;
      }
      case BodyNetworkKind::kDhn: {
        const int n = config.growing_units[l];
        DhnParams p;
        p.w_h1 = Eigen::MatrixXd::Zero(n, m);
        p.b_h1 = p.b_t1 = Eigen::MatrixXd::Zero(n, 1);
        p.w_h2 = Eigen::MatrixXd::Zero(m, n);
        p.b_h2 = p.b_t2 = Eigen::MatrixXd::Zero(m, 1);
        params_.dhn.push_back(p);
        break;
      }
      case BodyNetworkKind::kGruDhn: {
        const int n = config.growing_units[l];
        GruDhnParams p;
        p.gru1.w_x = Eigen::MatrixXd::Zero(3 * n, m);
        p.gru1.u = Eigen::MatrixXd::Zero(3 * n, n);
        p.gru1.b = Eigen::MatrixXd::Zero(3 * n, 1);
        p.b_t1 = Eigen::MatrixXd::Zero(n, 1);
        p.gru2.w_x = Eigen::MatrixXd::Zero(3 * m, n);
        p.gru2.u = Eigen::MatrixXd::Zero(3 * m, m);
        p.gru2.b = Eigen::MatrixXd::Zero(3 * m, 1);
        p.b_t2 = Eigen::MatrixXd::Zero(m, 1);
        params_.gru_dhn.push_back(p);
        break;
      }
    }
  }
  params_.w_out = Eigen::MatrixXd::Zero(config.num_classes, m);
  params_.b_out = Eigen::MatrixXd::Zero(config.num_classes, 1);
}

int BodyNetwork::NumParameters() const {
  Eigen::Index count = 0;
  BodyNetworkParams::ForEach(
      params_, "", [&](const std::string&, const Eigen::MatrixXd& t) { count += t.size(); });
  return static_cast<int>(count);
}

void BodyNetwork::InitializeRandom(std::uint64_t seed) {
  BodyRandom rng(seed);
  BodyNetworkParams::ForEach(params_, "", [&](const std::string& name, Eigen::MatrixXd& t) {
    if (EndsWith(name, "b_t2") || EndsWith(name, ".b_t")) {
      t.setConstant(-1.0);
    } else if (IsBias(name)) {
      t.setZero();
    } else {
      FillUniform(&t, 1.0 / std::sqrt(static_cast<double>(t.cols())), &rng);
    }
  });
}

BodyNetworkParams BodyNetwork::ZeroGradient() const { return ZeroLike(params_); }

void BodyNetwork::Forward(const Eigen::MatrixXd& frames, Workspace* ws) const {
  const int T = config_.window_frames;
  if (frames.rows() != config_.frame_features || frames.cols() == 0 || frames.cols() % T != 0) {
    std::ostringstream os;
    os << "BodyNetwork::Forward: input is " << frames.rows() << " x " << frames.cols()
       << ", expected " << config_.frame_features << " x (" << T << " * batch), batch >= 1";
    throw InputError(os.str());
  }
  if (!frames.allFinite()) {
    throw InputError("BodyNetwork::Forward: input has a non-finite value (NaN or inf)");
  }
  const int B = static_cast<int>(frames.cols()) / T;
  const int D = config_.frame_features;
  ws->batch = B;
  const Eigen::MatrixXd* top = nullptr;
  if (config_.kind == BodyNetworkKind::kGruDhn) {
    ws->concat = frames;
    ws->x0.noalias() = params_.w_in * frames;
    ws->x0.colwise() += params_.b_in.col(0);
    ws->gru_dhn.resize(config_.layers);
    const Eigen::MatrixXd* x = &ws->x0;
    for (int l = 0; l < config_.layers; ++l) {
      GruDhnForward(params_.gru_dhn[l], *x, T, &ws->gru_dhn[l]);
      x = &ws->gru_dhn[l].y;
    }
    ws->d_top = x->rightCols(B);  // the last step
    top = &ws->d_top;
  } else {
    ws->concat.resize(static_cast<Eigen::Index>(T) * D, B);
    for (int t = 0; t < T; ++t) ws->concat.middleRows(t * D, D) = frames.middleCols(t * B, B);
    ws->x0.noalias() = params_.w_in * ws->concat;
    ws->x0.colwise() += params_.b_in.col(0);
    const Eigen::MatrixXd* x = &ws->x0;
    if (config_.kind == BodyNetworkKind::kDhn) {
      ws->dhn.resize(config_.layers);
      for (int l = 0; l < config_.layers; ++l) {
        DhnForward(params_.dhn[l], *x, &ws->dhn[l]);
        x = &ws->dhn[l].y;
      }
    } else {
      ws->highway.resize(config_.layers);
      for (int l = 0; l < config_.layers; ++l) {
        HighwayForward(params_.highway[l], *x, &ws->highway[l]);
        x = &ws->highway[l].y;
      }
    }
    top = x;
  }
  ws->logits.noalias() = params_.w_out * (*top);
  ws->logits.colwise() += params_.b_out.col(0);
  Softmax(ws->logits, &ws->probabilities);
}

double BodyNetwork::Backward(Workspace* ws,
                             const std::vector<int>& labels,
                             BodyNetworkParams* grad) const {
  const int B = ws->batch;
  const int K = config_.num_classes;
  const int T = config_.window_frames;
  if (static_cast<int>(labels.size()) != B) {
    throw InputError("BodyNetwork::Backward: " + std::to_string(labels.size()) +
                     " labels for a batch of " + std::to_string(B));
  }
  for (int b = 0; b < B; ++b) {
    if (labels[b] < 0 || labels[b] >= K) {
      throw InputError("BodyNetwork::Backward: label[" + std::to_string(b) + "] = " +
                       std::to_string(labels[b]) + " is not in [0, " + std::to_string(K) + ")");
    }
  }
  Eigen::MatrixXd d_logits = ws->probabilities;
  double loss = 0.0;
  for (int b = 0; b < B; ++b) {
    loss -= std::log(std::max(ws->probabilities(labels[b], b), 1e-300));
    d_logits(labels[b], b) -= 1.0;
  }
  loss /= B;
  d_logits /= B;
  const Eigen::MatrixXd* top = nullptr;
  if (config_.kind == BodyNetworkKind::kGruDhn) {
    top = &ws->d_top;
  } else if (config_.kind == BodyNetworkKind::kDhn) {
    top = config_.layers > 0 ? &ws->dhn.back().y : &ws->x0;
  } else {
    top = &ws->highway.back().y;
  }
  grad->w_out.noalias() += d_logits * top->transpose();
  grad->b_out += d_logits.rowwise().sum();
  Eigen::MatrixXd d_y = params_.w_out.transpose() * d_logits;
  Eigen::MatrixXd d_x;
  if (config_.kind == BodyNetworkKind::kGruDhn) {
    Eigen::MatrixXd d_seq = Eigen::MatrixXd::Zero(config_.width, static_cast<Eigen::Index>(T) * B);
    d_seq.rightCols(B) = d_y;
    for (int l = config_.layers - 1; l >= 0; --l) {
      GruDhnBackward(params_.gru_dhn[l], ws->gru_dhn[l], d_seq, &grad->gru_dhn[l], &d_x);
      d_seq.swap(d_x);
    }
    d_y.swap(d_seq);
  } else if (config_.kind == BodyNetworkKind::kDhn) {
    for (int l = config_.layers - 1; l >= 0; --l) {
      DhnBackward(params_.dhn[l], ws->dhn[l], d_y, &grad->dhn[l], &d_x);
      d_y.swap(d_x);
    }
  } else {
    for (int l = config_.layers - 1; l >= 0; --l) {
      HighwayBackward(params_.highway[l], ws->highway[l], d_y, &grad->highway[l], &d_x);
      d_y.swap(d_x);
    }
  }
  grad->w_in.noalias() += d_y * ws->concat.transpose();
  grad->b_in += d_y.rowwise().sum();
  return loss;
}

Eigen::VectorXd BodyNetwork::GrowingGates(int layer) const {
  if (!IsDhnKind(config_.kind) || layer < 0 || layer >= config_.layers) {
    throw InputError("BodyNetwork::GrowingGates: no growing units in layer " +
                     std::to_string(layer) + " of a " + std::string(ToString(config_.kind)) +
                     " network with " + std::to_string(config_.layers) + " layers");
  }
  const Eigen::MatrixXd& b =
      config_.kind == BodyNetworkKind::kDhn ? params_.dhn[layer].b_t1 : params_.gru_dhn[layer].b_t1;
  return b.col(0).unaryExpr([](double v) { return 1.0 / (1.0 + std::exp(-v)); });
}

void BodyNetwork::GrowUnits(int layer,
                            int added,
                            std::uint64_t seed,
                            std::vector<BodyNetworkParams*> moments) {
  if (!IsDhnKind(config_.kind) || layer < 0 || layer >= config_.layers || added < 1) {
    throw InputError("BodyNetwork::GrowUnits: cannot add " + std::to_string(added) +
                     " units to layer " + std::to_string(layer) + " of a " +
                     std::string(ToString(config_.kind)) + " network with " +
                     std::to_string(config_.layers) +
                     " layers (need a DHN kind, a valid layer, "
                     "added >= 1)");
  }
  BodyRandom rng(seed);
  const double m = config_.width;
  const double n_new = config_.growing_units[layer] + added;
  auto grow = [&](BodyNetworkParams* p, BodyRandom* r) {
    if (config_.kind == BodyNetworkKind::kDhn) {
      DhnParams& d = p->dhn[layer];
      GrowRowBlocks(&d.w_h1, 1, added, 1.0 / std::sqrt(m), r);
      GrowRowBlocks(&d.b_h1, 1, added, 0.0, nullptr);
      GrowRowBlocks(&d.b_t1, 1, added, 0.0, nullptr);
      GrowCols(&d.w_h2, added);
    } else {
      GruDhnParams& g = p->gru_dhn[layer];
      GrowRowBlocks(&g.gru1.w_x, 3, added, 1.0 / std::sqrt(m), r);
      GrowCols(&g.gru1.u, added);
      GrowRowBlocks(&g.gru1.u, 3, added, 1.0 / std::sqrt(n_new), r);
      GrowRowBlocks(&g.gru1.b, 3, added, 0.0, nullptr);
      GrowRowBlocks(&g.b_t1, 1, added, 0.0, nullptr);
      GrowCols(&g.gru2.w_x, added);
    }
  };
  grow(&params_, &rng);
  for (BodyNetworkParams* moment : moments) grow(moment, nullptr);
  config_.growing_units[layer] += added;
}

// ---------------------------------------------------------------------------
// Model file.

void ValidateBodyModel(const BodyModel& model) {
  if (model.input_layout != kBodyInputLayout || model.normalisation != kBodyNormalisation ||
      model.network.config().frame_features != kBodyFrameFeatures) {
    throw InputError("BodyModel: input layout '" + model.input_layout + "', normalisation '" +
                     model.normalisation + "' with " +
                     std::to_string(model.network.config().frame_features) + " features: only " +
                     std::string(kBodyInputLayout) + ", " + std::string(kBodyNormalisation) + ", " +
                     std::to_string(kBodyFrameFeatures) + " are supported");
  }
  const auto& names = model.class_names;
  const int k = model.network.config().num_classes;
  if (static_cast<int>(names.size()) != k) {
    throw InputError("BodyModel: " + std::to_string(names.size()) + " class names for " +
                     std::to_string(k) + " classes");
  }
  std::set<std::string> seen;
  for (const std::string& name : names) {
    if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos) {
      throw InputError("BodyModel: class name '" + name + "' must be non-empty without spaces");
    }
    if (!seen.insert(name).second) throw InputError("BodyModel: class name '" + name + "' repeats");
  }
}

namespace {

class ModelParser {
 public:
  explicit ModelParser(const std::string& path) : reader_(path) {}

  // The next line's tokens; the first must be `keyword`, then `count`
  // values (-1 = at least one).
  std::vector<std::string_view> Expect(std::string_view keyword, int count) {
    if (!reader_.Next(&line_)) {
      throw ParseError(reader_.path(),
                       reader_.line_number() + 1,
                       std::string(keyword),
                       "unexpected end of file, expected '" + std::string(keyword) + "'");
    }
    auto tokens = SplitWhitespace(line_);
    if (tokens.empty() || tokens[0] != keyword) {
      throw Error(std::string(keyword),
                  "expected '" + std::string(keyword) + "', found '" +
                      (tokens.empty() ? std::string() : std::string(tokens[0])) + "'");
    }
    const int values = static_cast<int>(tokens.size()) - 1;
    if ((count >= 0 && values != count) || (count < 0 && values < 1)) {
      throw Error(std::string(keyword),
                  "has " + std::to_string(values) + " values, expected " +
                      (count >= 0 ? std::to_string(count) : std::string("at least 1")));
    }
    return tokens;
  }
  std::vector<std::string_view> NextTokens(const std::string& field) {
    if (!reader_.Next(&line_)) {
      throw ParseError(reader_.path(), reader_.line_number() + 1, field, "unexpected end of file");
    }
    return SplitWhitespace(line_);
  }
  bool AtEnd() {
    std::string rest;
    while (reader_.Next(&rest)) {
      if (!SplitWhitespace(rest).empty()) return false;
    }
    return true;
  }
  int Int(std::string_view token, const std::string& field, int min_value) {
    const long long v = ParseInt(token, reader_.Where(field));
    if (v < min_value || v > 1000000) {
      throw Error(field,
                  "value " + std::string(token) + " must be in [" + std::to_string(min_value) +
                      ", 1000000]");
    }
    return static_cast<int>(v);
  }
  double Double(std::string_view token, const std::string& field) {
    return ParseDouble(token, reader_.Where(field));
  }
  ParseError Error(const std::string& field, const std::string& message) const {
    return ParseError(reader_.path(), reader_.line_number(), field, message);
  }

 private:
  LineReader reader_;
  std::string line_;
};

}  // namespace

std::string BodyModelToString(const BodyModel& model) {
  ValidateBodyModel(model);
  const BodyNetworkConfig& c = model.network.config();
  std::ostringstream os;
  os << kMagic << ' ' << kFormatVersion << '\n';
  os << "kind " << ToString(c.kind) << '\n';
  os << "window_frames " << c.window_frames << '\n';
  os << "frame_features " << c.frame_features << '\n';
  os << "input_layout " << model.input_layout << '\n';
  os << "normalisation " << model.normalisation << '\n';
  os << "width " << c.width << '\n';
  os << "layers " << c.layers << '\n';
  if (!c.growing_units.empty()) {
    os << "growing_units";
    for (int n : c.growing_units) os << ' ' << n;
    os << '\n';
  }
  os << "classes " << c.num_classes;
  for (const auto& name : model.class_names) os << ' ' << name;
  os << '\n';
  char buffer[32];
  BodyNetworkParams::ForEach(
      model.network.params(), "", [&](const std::string& name, const Eigen::MatrixXd& t) {
        os << "tensor " << name << ' ' << t.rows() << ' ' << t.cols() << '\n';
        for (Eigen::Index i = 0; i < t.rows(); ++i) {
          for (Eigen::Index j = 0; j < t.cols(); ++j) {
            std::snprintf(buffer, sizeof(buffer), "%.17g", t(i, j));
            os << (j ? " " : "") << buffer;
          }
          os << '\n';
        }
      });
  os << "end\n";
  return os.str();
}

void SaveBodyModel(const BodyModel& model, const std::string& path) {
  WriteFileAtomically(path, BodyModelToString(model));
}

void LoadBodyModel(const std::string& path, BodyModel* model) {
  ModelParser p(path);
  auto tokens = p.Expect(kMagic, 1);
  if (tokens[1] != std::to_string(kFormatVersion)) {
    throw p.Error("version",
                  "format version '" + std::string(tokens[1]) +
                      "' is not supported (this build "
                      "reads version " +
                      std::to_string(kFormatVersion) + ")");
  }
  BodyNetworkConfig config;
  tokens = p.Expect("kind", 1);
  try {
    config.kind = BodyNetworkKindFromString(tokens[1]);
  } catch (const InputError& e) {
    throw p.Error("kind", e.what());
  }
  config.window_frames = p.Int(p.Expect("window_frames", 1)[1], "window_frames", 1);
  config.frame_features = p.Int(p.Expect("frame_features", 1)[1], "frame_features", 1);
  BodyModel loaded;
  loaded.input_layout = std::string(p.Expect("input_layout", 1)[1]);
  if (loaded.input_layout != kBodyInputLayout || config.frame_features != kBodyFrameFeatures) {
    throw p.Error("input_layout",
                  "input layout '" + loaded.input_layout + "' with " +
                      std::to_string(config.frame_features) + " features is not supported (only " +
                      std::string(kBodyInputLayout) + " with " +
                      std::to_string(kBodyFrameFeatures) + ")");
  }
  loaded.normalisation = std::string(p.Expect("normalisation", 1)[1]);
  if (loaded.normalisation != kBodyNormalisation) {
    throw p.Error("normalisation",
                  "normalisation '" + loaded.normalisation + "' is not supported (only " +
                      std::string(kBodyNormalisation) + ")");
  }
  config.width = p.Int(p.Expect("width", 1)[1], "width", 1);
  config.layers = p.Int(p.Expect("layers", 1)[1], "layers", 1);
  config.growing_units.clear();
  if (IsDhnKind(config.kind)) {
    tokens = p.Expect("growing_units", config.layers);
    for (int l = 0; l < config.layers; ++l)
      config.growing_units.push_back(p.Int(tokens[l + 1], "growing_units", 1));
  }
  tokens = p.Expect("classes", -1);
  config.num_classes = p.Int(tokens[1], "classes", 2);
  if (static_cast<int>(tokens.size()) != config.num_classes + 2) {
    throw p.Error("classes",
                  std::to_string(tokens.size() - 2) + " class names for " +
                      std::to_string(config.num_classes) + " classes");
  }
  std::string why;
  if (!config.IsValid(&why)) throw p.Error("header", why);
  loaded.network = BodyNetwork(config);
  loaded.class_names.clear();
  for (int k = 0; k < config.num_classes; ++k) loaded.class_names.emplace_back(tokens[k + 2]);
  try {
    ValidateBodyModel(loaded);
  } catch (const InputError& e) {
    throw p.Error("classes", e.what());
  }
  BodyNetworkParams::ForEach(
      loaded.network.mutable_params(), "", [&](const std::string& name, Eigen::MatrixXd& t) {
        auto head = p.Expect("tensor", 3);
        if (head[1] != name) {
          throw p.Error(
              "tensor",
              "tensor '" + std::string(head[1]) + "' where the layout has '" + name + "'");
        }
        const long long rows = p.Int(head[2], "rows", 1);
        const long long cols = p.Int(head[3], "cols", 1);
        if (rows != t.rows() || cols != t.cols()) {
          throw p.Error("tensor",
                        "tensor '" + name + "' is " + std::to_string(rows) + " x " +
                            std::to_string(cols) + ", the header implies " +
                            std::to_string(t.rows()) + " x " + std::to_string(t.cols()));
        }
        for (Eigen::Index i = 0; i < t.rows(); ++i) {
          const std::string field = name + " row " + std::to_string(i);
          auto values = p.NextTokens(field);
          if (static_cast<Eigen::Index>(values.size()) != t.cols()) {
            throw p.Error(
                field,
                std::to_string(values.size()) + " numbers, expected " + std::to_string(t.cols()));
          }
          for (Eigen::Index j = 0; j < t.cols(); ++j) t(i, j) = p.Double(values[j], field);
        }
      });
  p.Expect("end", 0);
  if (!p.AtEnd()) throw p.Error("end", "content after 'end'");
  *model = std::move(loaded);
}

}  // namespace bcm::perception
