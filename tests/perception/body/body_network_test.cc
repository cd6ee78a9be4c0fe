// Gradient checks (central differences, double precision) of every layer
// of body_layers.h and of the full networks; growth; the model file.
#include "bcm/perception/body/body_network.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/body/body_layers.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

Eigen::MatrixXd Random(int rows, int cols, BodyRandom* rng, double scale = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = rng->Uniform(-scale, scale);
  return m;
}

template <class P>
void Randomize(P* p, BodyRandom* rng) {
  P::ForEach(*p, "", [&](const std::string&, Eigen::MatrixXd& t) {
    t = Random(static_cast<int>(t.rows()), static_cast<int>(t.cols()), rng, 0.8);
  });
}

// Compares analytic gradients with central differences of `loss` for every
// entry of every tensor of `params` (and of `x` when given).
template <class P>
void ExpectGradientsMatch(P* params,
                          const P& analytic,
                          const std::function<double()>& loss,
                          Eigen::MatrixXd* x = nullptr,
                          const Eigen::MatrixXd* analytic_dx = nullptr) {
  const double h = 1e-6;
  int checked = 0;
  auto check = [&](const std::string& name, Eigen::MatrixXd& t, const Eigen::MatrixXd& g) {
    ASSERT_EQ(t.rows(), g.rows()) << name;
    ASSERT_EQ(t.cols(), g.cols()) << name;
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      const double keep = t.data()[i];
      t.data()[i] = keep + h;
      const double up = loss();
      t.data()[i] = keep - h;
      const double down = loss();
      t.data()[i] = keep;
      const double numeric = (up - down) / (2 * h);
      const double a = g.data()[i];
      EXPECT_NEAR(a, numeric, 1e-7 + 1e-5 * std::abs(numeric)) << name << "[" << i << "]";
      ++checked;
    }
  };
  std::vector<std::pair<std::string, const Eigen::MatrixXd*>> grads;
  P::ForEach(analytic, "", [&](const std::string& name, const Eigen::MatrixXd& g) {
    grads.emplace_back(name, &g);
  });
  std::size_t k = 0;
  P::ForEach(*params, "", [&](const std::string& name, Eigen::MatrixXd& t) {
    ASSERT_EQ(grads[k].first, name);
    check(name, t, *grads[k].second);
    ++k;
  });
  if (x) check("x", *x, *analytic_dx);
  EXPECT_GT(checked, 0);
}

TEST(BodyLayers, HighwayGradientsMatchFiniteDifferences) {
  BodyRandom rng(1);
  const int m = 4, B = 3;
  HighwayParams p{Random(m, m, &rng), Random(m, 1, &rng), Random(m, m, &rng), Random(m, 1, &rng)};
  Eigen::MatrixXd x = Random(m, B, &rng);
  const Eigen::MatrixXd r = Random(m, B, &rng);
  HighwayCache cache;
  auto loss = [&] {
    HighwayCache c;
    HighwayForward(p, x, &c);
    return (c.y.array() * r.array()).sum();
  };
  HighwayForward(p, x, &cache);
  HighwayParams grad = ZeroLike(p);
  Eigen::MatrixXd dx;
  HighwayBackward(p, cache, r, &grad, &dx);
  ExpectGradientsMatch(&p, grad, loss, &x, &dx);
}

TEST(BodyLayers, HighwayWithClosedGateIsIdentity) {
  BodyRandom rng(2);
  HighwayParams p{Random(3, 3, &rng),
                  Random(3, 1, &rng),
                  Random(3, 3, &rng),
                  Eigen::MatrixXd::Constant(3, 1, -60.0)};
  p.w_t.setZero();
  const Eigen::MatrixXd x = Random(3, 2, &rng);
  HighwayCache c;
  HighwayForward(p, x, &c);
  EXPECT_TRUE(c.y.isApprox(x, 1e-12));
}

TEST(BodyLayers, DhnGradientsMatchFiniteDifferences) {
  BodyRandom rng(3);
  const int m = 4, n = 3, B = 2;
  DhnParams p{Random(n, m, &rng),
              Random(n, 1, &rng),
              Random(n, 1, &rng),
              Random(m, n, &rng),
              Random(m, 1, &rng),
              Random(m, 1, &rng)};
  Eigen::MatrixXd x = Random(m, B, &rng);
  const Eigen::MatrixXd r = Random(m, B, &rng);
  auto loss = [&] {
    DhnCache c;
    DhnForward(p, x, &c);
    return (c.y.array() * r.array()).sum();
  };
  DhnCache cache;
  DhnForward(p, x, &cache);
  DhnParams grad = ZeroLike(p);
  Eigen::MatrixXd dx;
  DhnBackward(p, cache, r, &grad, &dx);
  ExpectGradientsMatch(&p, grad, loss, &x, &dx);
}

TEST(BodyLayers, DhnMatchesEquations10And11) {
  // One sample by hand: d = sig(b_T1) relu(W_H1 X + b_H1), y = sig(b_T2)
  // relu(W_H2 d + b_H2) + (1 - sig(b_T2)) X.
  DhnParams p;
  p.w_h1 = (Eigen::MatrixXd(1, 2) << 1.0, -1.0).finished();
  p.b_h1 = Eigen::MatrixXd::Constant(1, 1, 0.5);
  p.b_t1 = Eigen::MatrixXd::Zero(1, 1);  // T1 = 0.5
  p.w_h2 = (Eigen::MatrixXd(2, 1) << 2.0, -3.0).finished();
  p.b_h2 = Eigen::MatrixXd::Zero(2, 1);
  p.b_t2 = Eigen::MatrixXd::Zero(2, 1);  // T2 = 0.5
  const Eigen::MatrixXd x = (Eigen::MatrixXd(2, 1) << 2.0, 1.0).finished();
  DhnCache c;
  DhnForward(p, x, &c);
  // W_H1 X + b = 1.5 -> d = 0.75; H2 = relu(1.5, -2.25) = (1.5, 0).
  EXPECT_NEAR(c.d(0, 0), 0.75, 1e-15);
  EXPECT_NEAR(c.y(0, 0), 0.5 * 1.5 + 0.5 * 2.0, 1e-15);
  EXPECT_NEAR(c.y(1, 0), 0.5 * 0.0 + 0.5 * 1.0, 1e-15);
}

TEST(BodyLayers, GruGradientsMatchFiniteDifferencesThroughTime) {
  BodyRandom rng(4);
  const int k = 3, h = 4, T = 4, B = 2;
  GruParams p{Random(3 * h, k, &rng), Random(3 * h, h, &rng), Random(3 * h, 1, &rng)};
  Eigen::MatrixXd a = Random(k, T * B, &rng);
  const Eigen::MatrixXd r = Random(h, T * B, &rng);
  auto loss = [&] {
    GruCache c;
    GruForward(p, a, T, &c);
    return (c.h.array() * r.array()).sum();
  };
  GruCache cache;
  GruForward(p, a, T, &cache);
  GruParams grad = ZeroLike(p);
  Eigen::MatrixXd da;
  GruBackward(p, cache, r, &grad, &da);
  ExpectGradientsMatch(&p, grad, loss, &a, &da);
}

TEST(BodyLayers, GruStepMatchesChoEquations) {
  BodyRandom rng(5);
  const int k = 2, h = 3, T = 2;
  GruParams p{Random(3 * h, k, &rng), Random(3 * h, h, &rng), Random(3 * h, 1, &rng)};
  const Eigen::MatrixXd a = Random(k, T, &rng);
  GruCache c;
  GruForward(p, a, T, &c);
  auto sig = [](const Eigen::VectorXd& v) {
    return Eigen::VectorXd((1.0 + (-v.array()).exp()).inverse());
  };
  Eigen::VectorXd state = Eigen::VectorXd::Zero(h);
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd x = a.col(t);
    const Eigen::VectorXd z = sig(p.w_x.topRows(h) * x + p.u.topRows(h) * state + p.b.topRows(h));
    const Eigen::VectorXd rr =
        sig(p.w_x.middleRows(h, h) * x + p.u.middleRows(h, h) * state + p.b.middleRows(h, h));
    const Eigen::VectorXd cand =
        (p.w_x.bottomRows(h) * x + p.u.bottomRows(h) * rr.cwiseProduct(state) + p.b.bottomRows(h))
            .array()
            .tanh()
            .matrix();
    state = (1.0 - z.array()).matrix().cwiseProduct(state) + z.cwiseProduct(cand);
    EXPECT_TRUE(c.h.col(t).isApprox(state, 1e-13)) << "step " << t;
  }
}

TEST(BodyLayers, GruDhnGradientsMatchFiniteDifferences) {
  BodyRandom rng(6);
  const int m = 3, n = 2, T = 3, B = 2;
  GruDhnParams p;
  p.gru1 = {Random(3 * n, m, &rng), Random(3 * n, n, &rng), Random(3 * n, 1, &rng)};
  p.gru2 = {Random(3 * m, n, &rng), Random(3 * m, m, &rng), Random(3 * m, 1, &rng)};
  p.b_t1 = Random(n, 1, &rng);
  p.b_t2 = Random(m, 1, &rng);
  Eigen::MatrixXd x = Random(m, T * B, &rng);
  const Eigen::MatrixXd r = Random(m, T * B, &rng);
  auto loss = [&] {
    GruDhnCache c;
    GruDhnForward(p, x, T, &c);
    return (c.y.array() * r.array()).sum();
  };
  GruDhnCache cache;
  GruDhnForward(p, x, T, &cache);
  GruDhnParams grad = ZeroLike(p);
  Eigen::MatrixXd dx;
  GruDhnBackward(p, cache, r, &grad, &dx);
  ExpectGradientsMatch(&p, grad, loss, &x, &dx);
}

BodyNetworkConfig TinyConfig(BodyNetworkKind kind) {
  BodyNetworkConfig c;
  c.kind = kind;
  c.window_frames = 3;
  c.frame_features = 4;
  c.width = 3;
  c.layers = 2;
  c.growing_units = kind == BodyNetworkKind::kHighway ? std::vector<int>{} : std::vector<int>{2, 3};
  c.num_classes = 3;
  return c;
}

void CheckNetworkGradient(BodyNetwork* net) {
  BodyRandom rng(11);
  // Random (not initial) values everywhere, so that every gate matters.
  Randomize(&net->mutable_params(), &rng);
  const int B = 3;
  const Eigen::MatrixXd frames =
      Random(net->config().frame_features, net->config().window_frames * B, &rng);
  const std::vector<int> labels = {0, 2, 1};
  BodyNetwork::Workspace ws;
  auto loss = [&] {
    BodyNetwork::Workspace w;
    net->Forward(frames, &w);
    double l = 0.0;
    for (int b = 0; b < B; ++b) l -= std::log(w.probabilities(labels[b], b));
    return l / B;
  };
  net->Forward(frames, &ws);
  BodyNetworkParams grad = net->ZeroGradient();
  const double l = net->Backward(&ws, labels, &grad);
  EXPECT_NEAR(l, loss(), 1e-12);
  ExpectGradientsMatch(&net->mutable_params(), grad, loss);
}

TEST(BodyNetwork, GruDhnNetworkGradientsMatchFiniteDifferences) {
  BodyNetwork net(TinyConfig(BodyNetworkKind::kGruDhn));
  CheckNetworkGradient(&net);
}

TEST(BodyNetwork, DhnNetworkGradientsMatchFiniteDifferences) {
  BodyNetwork net(TinyConfig(BodyNetworkKind::kDhn));
  CheckNetworkGradient(&net);
}

TEST(BodyNetwork, HighwayNetworkGradientsMatchFiniteDifferences) {
  BodyNetwork net(TinyConfig(BodyNetworkKind::kHighway));
  CheckNetworkGradient(&net);
}

TEST(BodyNetwork, ProbabilitiesArePositiveAndSumToOne) {
  for (auto kind : {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn, BodyNetworkKind::kHighway}) {
    BodyNetwork net(TinyConfig(kind));
    net.InitializeRandom(3);
    BodyRandom rng(4);
    BodyNetwork::Workspace ws;
    net.Forward(Random(4, 3 * 5, &rng, 3.0), &ws);
    ASSERT_EQ(ws.probabilities.rows(), 3);
    ASSERT_EQ(ws.probabilities.cols(), 5);
    for (int b = 0; b < 5; ++b) {
      EXPECT_NEAR(ws.probabilities.col(b).sum(), 1.0, 1e-12);
      EXPECT_GT(ws.probabilities.col(b).minCoeff(), 0.0);
    }
  }
}

TEST(BodyNetwork, BatchColumnsAreIndependent) {
  // Sample b of a batch gives the same probabilities as alone: the
  // time-major layout does not mix samples.
  BodyNetwork net(TinyConfig(BodyNetworkKind::kGruDhn));
  net.InitializeRandom(5);
  BodyRandom rng(6);
  const Eigen::MatrixXd frames = Random(4, 3 * 4, &rng);
  BodyNetwork::Workspace ws;
  net.Forward(frames, &ws);
  const Eigen::MatrixXd all = ws.probabilities;
  Eigen::MatrixXd one(4, 3);
  for (int t = 0; t < 3; ++t) one.col(t) = frames.col(t * 4 + 2);
  net.Forward(one, &ws);
  EXPECT_TRUE(ws.probabilities.col(0).isApprox(all.col(2), 1e-13));
}

TEST(BodyNetwork, GrowUnitsKeepsOutputAndGradientsStayCorrect) {
  for (auto kind : {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn}) {
    BodyNetwork net(TinyConfig(kind));
    net.InitializeRandom(8);
    BodyRandom rng(9);
    const Eigen::MatrixXd frames = Random(4, 3 * 2, &rng);
    BodyNetwork::Workspace ws;
    net.Forward(frames, &ws);
    const Eigen::MatrixXd before = ws.probabilities;
    BodyNetworkParams moment = ZeroLike(net.params());
    net.GrowUnits(1, 2, 77, {&moment});
    EXPECT_EQ(net.config().growing_units, (std::vector<int>{2, 5}));
    EXPECT_EQ(net.GrowingGates(1).size(), 5);
    EXPECT_NEAR(net.GrowingGates(1)(4), 0.5, 1e-15);  // b_T1 = 0
    net.Forward(frames, &ws);
    EXPECT_TRUE(ws.probabilities.isApprox(before, 1e-13)) << ToString(kind);
    // The moments grew with the parameters (same shapes).
    std::vector<Eigen::Index> a, b;
    BodyNetworkParams::ForEach(net.params(), "", [&](const std::string&, const Eigen::MatrixXd& t) {
      a.push_back(t.size());
    });
    BodyNetworkParams::ForEach(moment, "", [&](const std::string&, const Eigen::MatrixXd& t) {
      b.push_back(t.size());
      EXPECT_EQ(t.squaredNorm(), 0.0);
    });
    EXPECT_EQ(a, b);
    CheckNetworkGradient(&net);
  }
}

TEST(BodyNetwork, GrowUnitsRejectsHighwayAndBadLayers) {
  BodyNetwork highway(TinyConfig(BodyNetworkKind::kHighway));
  EXPECT_THROW(highway.GrowUnits(0, 1, 1), InputError);
  EXPECT_THROW(highway.GrowingGates(0), InputError);
  BodyNetwork net(TinyConfig(BodyNetworkKind::kDhn));
  EXPECT_THROW(net.GrowUnits(2, 1, 1), InputError);
  EXPECT_THROW(net.GrowUnits(0, 0, 1), InputError);
  EXPECT_EQ(net.config().growing_units, (std::vector<int>{2, 3}));
}

TEST(BodyNetworkConfig, DefaultsValidAndEachBadFieldRejected) {
  std::string why;
  EXPECT_TRUE(BodyNetworkConfig{}.IsValid(&why)) << why;
  auto bad = [](auto mutate, const std::string& field) {
    BodyNetworkConfig c;
    mutate(c);
    std::string w;
    EXPECT_FALSE(c.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
    EXPECT_THROW(BodyNetwork{c}, std::invalid_argument);
  };
  bad([](BodyNetworkConfig& c) { c.window_frames = 0; }, "window_frames");
  bad([](BodyNetworkConfig& c) { c.frame_features = 0; }, "frame_features");
  bad([](BodyNetworkConfig& c) { c.width = 0; }, "width");
  bad([](BodyNetworkConfig& c) { c.layers = 0; }, "layers");
  bad([](BodyNetworkConfig& c) { c.num_classes = 1; }, "num_classes");
  bad([](BodyNetworkConfig& c) { c.growing_units = {8}; }, "growing_units");
  bad([](BodyNetworkConfig& c) { c.growing_units = {8, 0}; }, "growing_units[1]");
  bad(
      [](BodyNetworkConfig& c) {
        c.kind = BodyNetworkKind::kHighway;
        c.growing_units = {1, 1};
      },
      "growing_units");
}

TEST(BodyNetwork, ForwardRejectsBadInput) {
  BodyNetwork net(TinyConfig(BodyNetworkKind::kGruDhn));
  BodyNetwork::Workspace ws;
  EXPECT_THROW(net.Forward(Eigen::MatrixXd::Zero(5, 3), &ws), InputError);  // rows
  EXPECT_THROW(net.Forward(Eigen::MatrixXd::Zero(4, 4), &ws), InputError);  // not 3 * B
  EXPECT_THROW(net.Forward(Eigen::MatrixXd::Zero(4, 0), &ws), InputError);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(4, 3);
  nan(1, 1) = std::nan("");
  try {
    net.Forward(nan, &ws);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos);
  }
  net.Forward(Eigen::MatrixXd::Zero(4, 3), &ws);
  BodyNetworkParams grad = net.ZeroGradient();
  EXPECT_THROW(net.Backward(&ws, {3}, &grad), InputError);
  EXPECT_THROW(net.Backward(&ws, {0, 1}, &grad), InputError);
}

TEST(BodyNetworkKind, RoundTripsNames) {
  for (auto k : {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn, BodyNetworkKind::kHighway})
    EXPECT_EQ(BodyNetworkKindFromString(ToString(k)), k);
  EXPECT_THROW(BodyNetworkKindFromString("lstm"), InputError);
}

BodyModel TinyModel(BodyNetworkKind kind) {
  BodyNetworkConfig c = TinyConfig(kind);
  c.frame_features = kBodyFrameFeatures;
  BodyModel model;
  model.network = BodyNetwork(c);
  model.network.InitializeRandom(21);
  return model;
}

bool SameWeights(const BodyNetwork& a, const BodyNetwork& b) {
  if (!(a.config() == b.config())) return false;
  std::vector<Eigen::MatrixXd> ta, tb;
  BodyNetworkParams::ForEach(
      a.params(), "", [&](const std::string&, const Eigen::MatrixXd& t) { ta.push_back(t); });
  BodyNetworkParams::ForEach(
      b.params(), "", [&](const std::string&, const Eigen::MatrixXd& t) { tb.push_back(t); });
  if (ta.size() != tb.size()) return false;
  for (std::size_t i = 0; i < ta.size(); ++i)
    if (ta[i].rows() != tb[i].rows() || ta[i].cols() != tb[i].cols() || ta[i] != tb[i])
      return false;
  return true;
}

TEST(BodyModelFile, SaveLoadRoundTripIsExact) {
  for (auto kind : {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn, BodyNetworkKind::kHighway}) {
    const BodyModel model = TinyModel(kind);
    const std::string path = testing::TempDir() + "/model_" + std::string(ToString(kind)) + ".txt";
    SaveBodyModel(model, path);
    BodyModel loaded = TinyModel(BodyNetworkKind::kDhn);
    LoadBodyModel(path, &loaded);
    EXPECT_TRUE(SameWeights(model.network, loaded.network)) << ToString(kind);
    EXPECT_EQ(loaded.class_names, model.class_names);
    EXPECT_EQ(BodyModelToString(loaded), BodyModelToString(model));
  }
}

// Replaces the first occurrence of `from` in the saved text of a model.
std::string Corrupt(const std::string& text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  std::string out = text;
  out.replace(pos, from.size(), to);
  return out;
}

TEST(BodyModelFile, CorruptFilesThrowParseErrorWithLineAndLeaveModelUnchanged) {
  const BodyModel original = TinyModel(BodyNetworkKind::kGruDhn);
  const std::string text = BodyModelToString(original);
  struct Case {
    std::string name, content;
    std::size_t line;
    std::string field;
  };
  const std::string first_tensor_row = text.substr(text.find("tensor w_in"));
  const std::string row0 =
      first_tensor_row.substr(first_tensor_row.find('\n') + 1,
                              first_tensor_row.find('\n', first_tensor_row.find('\n') + 1) -
                                  first_tensor_row.find('\n') - 1);
  std::vector<Case> cases = {
      {"magic", Corrupt(text, "bcm-body-model 1", "bcm-hand-model 1"), 1, "bcm-body-model"},
      {"version", Corrupt(text, "bcm-body-model 1", "bcm-body-model 2"), 1, "version"},
      {"kind", Corrupt(text, "kind gru_dhn", "kind lstm"), 2, "kind"},
      {"layout", Corrupt(text, "coco18_xy_mask", "body25_xy"), 5, "input_layout"},
      {"normalisation", Corrupt(text, "window_hip_centre_torso", "none"), 6, "normalisation"},
      {"width", Corrupt(text, "width 3", "width x"), 7, "width"},
      {"growing", Corrupt(text, "growing_units 2 3", "growing_units 2"), 9, "growing_units"},
      {"classes",
       Corrupt(text, "classes 3 stand sit pick_up", "classes 3 stand sit"),
       10,
       "classes"},
      {"duplicate class", Corrupt(text, "stand sit pick_up", "stand sit sit"), 10, "classes"},
      {"tensor name", Corrupt(text, "tensor b_in", "tensor b_xx"), 0, "tensor"},
      {"tensor shape", Corrupt(text, "tensor b_in 3 1", "tensor b_in 4 1"), 0, "tensor"},
      {"nan", Corrupt(text, row0, "nan" + row0.substr(row0.find(' '))), 12, "w_in row 0"},
      {"short row", Corrupt(text, row0, row0.substr(0, row0.rfind(' '))), 12, "w_in row 0"},
      {"no end", text.substr(0, text.rfind("end")), 0, "end"},
      {"after end", text + "tensor extra 1 1\n", 0, "end"},
      {"truncated", text.substr(0, text.size() / 2), 0, ""},
  };
  for (const Case& c : cases) {
    const std::string path =
        testing::WriteTempFile("bad_" + std::to_string(&c - &cases[0]), c.content);
    BodyModel model = original;
    try {
      LoadBodyModel(path, &model);
      ADD_FAILURE() << c.name << ": no error";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.path(), path) << c.name;
      if (c.line > 0) {
        EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
      }
      EXPECT_GT(e.line(), 0u) << c.name;
      if (!c.field.empty()) {
        EXPECT_EQ(e.field(), c.field) << c.name << ": " << e.what();
      }
    }
    EXPECT_TRUE(SameWeights(model.network, original.network)) << c.name;
    EXPECT_EQ(model.class_names, original.class_names) << c.name;
  }
}

TEST(BodyModelFile, MissingFileIsInputErrorAndBadNamesRefusedOnSave) {
  BodyModel model = TinyModel(BodyNetworkKind::kDhn);
  EXPECT_THROW(LoadBodyModel(testing::TempDir() + "/nope.txt", &model), InputError);
  model.class_names = {"stand", "sit"};
  EXPECT_THROW(SaveBodyModel(model, testing::TempDir() + "/x.txt"), InputError);
  model.class_names = {"stand", "sit down", "pick_up"};
  EXPECT_THROW(SaveBodyModel(model, testing::TempDir() + "/x.txt"), InputError);
  std::ifstream in(testing::TempDir() + "/x.txt");
  EXPECT_FALSE(in.good());  // nothing written
}

}  // namespace
}  // namespace bcm::perception
