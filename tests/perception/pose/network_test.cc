// The pose CNN on OpenCV DNN: loading and its errors, the Caffe path (on a
// small weight-free network written here), and the real shared network on
// the sample photos images/p1-p3.jpg.
#include "bcm/perception/pose/network.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/pose/keypoint_layout.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

std::string ModelPath() {
  return testing::SharedDir() + "/models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb";
}

PoseNetwork::Options RealOptions() {
  PoseNetwork::Options o;
  o.model_path = ModelPath();
  return o;
}

// A Caffe network without weights: 8 x 8 average pooling of the image,
// concatenated `copies` times (3 channels each) as "concat_stage7".
void WriteFakeCaffe(const std::string& stem, int copies) {
  std::ofstream p(stem + ".prototxt");
  p << "name: \"fake\"\ninput: \"image\"\ninput_dim: 1\ninput_dim: 3\ninput_dim: 368\n"
       "input_dim: 432\n"
       "layer { name: \"pool\" type: \"Pooling\" bottom: \"image\" top: \"pool\"\n"
       "  pooling_param { pool: AVE kernel_size: 8 stride: 8 } }\n"
       "layer { name: \"concat_stage7\" type: \"Concat\"\n";
  for (int i = 0; i < copies; ++i) p << "  bottom: \"pool\"\n";
  p << "  top: \"concat_stage7\" concat_param { axis: 1 } }\n";
  std::ofstream(stem + ".caffemodel");  // an empty NetParameter: no weights needed
}

// The real network, loaded once for the tests that only run it.
class PoseNetworkOnPhotos : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { network_ = new PoseNetwork(RealOptions()); }
  static void TearDownTestSuite() {
    delete network_;
    network_ = nullptr;
  }
  static PoseNetwork* network_;
};
PoseNetwork* PoseNetworkOnPhotos::network_ = nullptr;

std::string ConstructionError(const PoseNetwork::Options& o) {
  try {
    PoseNetwork network(o);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no throw";
}

TEST(PoseNetwork, DefaultOptionsNeedOnlyAModel) {
  std::string why;
  EXPECT_FALSE(PoseNetwork::Options{}.IsValid(&why));
  EXPECT_NE(why.find("model_path"), std::string::npos);
  EXPECT_TRUE(RealOptions().IsValid(&why)) << why;
}

TEST(PoseNetwork, BadOptionsAreRejectedByName) {
  auto check = [](auto mutate, const std::string& field) {
    PoseNetwork::Options o = RealOptions();
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(PoseNetwork{o}, std::invalid_argument) << field;
  };
  check([](auto& o) { o.model_path = "net.onnx"; }, "model_path");
  check([](auto& o) { o.prototxt_path = "x.prototxt"; }, "prototxt_path");
  check([](auto& o) { o.model_path = "x.caffemodel"; }, "prototxt_path");
  check([](auto& o) { o.input_width = 430; }, "input_width");
  check([](auto& o) { o.input_height = 0; }, "input_height");
  check([](auto& o) { o.input_scale = 2.0; }, "input_scale");
  check([](auto& o) { o.input_mean = -1.0; }, "input_mean");
  check([](auto& o) { o.num_threads = -1; }, "num_threads");
  check([](auto& o) { o.num_threads = 257; }, "num_threads");
  check([](auto& o) { o.decoder.num_samples = 0; }, "decoder.num_samples");
}

TEST(PoseNetwork, MissingModelFileIsAClearInputError) {
  PoseNetwork::Options o;
  o.model_path = testing::TempDir() + "/missing.pb";
  try {
    PoseNetwork network(o);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.pb' does not exist"), std::string::npos)
        << e.what();
  }
}

TEST(PoseNetwork, FileThatIsNoModelIsAnInputError) {
  PoseNetwork::Options o;
  o.model_path = testing::WriteTempFile("junk.pb", "this is not a protobuf graph");
  EXPECT_NE(ConstructionError(o).find("OpenCV cannot load"), std::string::npos)
      << ConstructionError(o);
}

TEST(PoseNetwork, InputSizeTheGraphCannotTakeIsAnInputError) {
  PoseNetwork::Options o = RealOptions();
  o.input_width = 656;
  const std::string what = ConstructionError(o);
  EXPECT_NE(what.find("on a 656 x 368 input failed"), std::string::npos) << what;
}

TEST(PoseNetwork, WrongOutputShapeIsAnInputErrorNamingTheShape) {
  const std::string stem = testing::TempDir() + "/three";
  WriteFakeCaffe(stem, 1);
  PoseNetwork::Options o;
  o.model_path = stem + ".caffemodel";
  o.prototxt_path = stem + ".prototxt";
  const std::string what = ConstructionError(o);
  EXPECT_NE(what.find("outputs 1 x 3 x 46 x 54"), std::string::npos) << what;
  EXPECT_NE(what.find("expected 1 x 57"), std::string::npos) << what;
}

TEST(PoseNetwork, CaffeModelsTakeTheSamePath) {
  const std::string stem = testing::TempDir() + "/fake57";
  WriteFakeCaffe(stem, 19);
  PoseNetwork::Options o;
  o.model_path = stem + ".caffemodel";
  o.prototxt_path = stem + ".prototxt";
  PoseNetwork network(o);
  EXPECT_EQ(network.format(), ModelFormat::kCaffe);
  EXPECT_DOUBLE_EQ(network.stride_px(), 8.0);
  InputTransform t;
  const Image image = PoseNetwork::ReadImage(testing::SharedData("images/p1.jpg"));
  const PoseMaps maps = network.ComputeMaps(image, &t);
  ASSERT_EQ(maps.heatmaps.size(), 19u);
  ASSERT_EQ(maps.pafs.size(), 38u);
  EXPECT_EQ(maps.width(), 54);
  EXPECT_EQ(maps.height(), 46);
  // Average pooling of (x - 128) / 256: every value within [-0.5, 0.5].
  for (const auto& m : maps.heatmaps) {
    EXPECT_GE(m.minCoeff(), -0.5f);
    EXPECT_LE(m.maxCoeff(), 0.5f);
  }
  // Channel 0 is the blue mean (BGR order) of the cell's 8 x 8 pixels.
  EXPECT_TRUE((maps.heatmaps[0] == maps.heatmaps[3]).all());
}

TEST_F(PoseNetworkOnPhotos, UnreadableImagesAreInputErrors) {
  PoseNetwork& network = *network_;
  EXPECT_THROW((void)network.EstimateFile(testing::TempDir() + "/none.jpg"), InputError);
  const std::string text = testing::WriteTempFile("text.jpg", "not a jpeg");
  try {
    (void)network.EstimateFile(text);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("text.jpg"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)network.Estimate(Image{}), InputError);
  // The network is unchanged by the failures.
  EXPECT_EQ(network.EstimateFile(testing::SharedData("images/p1.jpg")).people.size(), 1u);
}

TEST_F(PoseNetworkOnPhotos, LetterboxTransformMapsBackToTheImage) {
  PoseNetwork& network = *network_;
  const Image image = PoseNetwork::ReadImage(testing::SharedData("images/p1.jpg"));
  ASSERT_EQ(image.width(), 217);
  ASSERT_EQ(image.height(), 232);
  InputTransform t;
  (void)network.ComputeMaps(image, &t);
  // 217 x 232 into 432 x 368: height-limited, 344 x 368, centred (pad 44).
  EXPECT_DOUBLE_EQ(t.scale_y, 368.0 / 232.0);
  EXPECT_DOUBLE_EQ(t.scale_x, 344.0 / 217.0);
  EXPECT_DOUBLE_EQ(t.pad_x, 44.0);
  EXPECT_DOUBLE_EQ(t.pad_y, 0.0);
  EXPECT_NEAR(t.ToImage({44.0 - 0.5, -0.5}).x(), -0.5, 1e-12);  // image corner
  EXPECT_NEAR(t.ToImage({44.0 + 344.0 - 0.5, 367.5}).y(), 231.5, 1e-12);

  // Letterboxed and stretched inputs agree on where the person is.
  PoseNetwork::Options stretch = RealOptions();
  stretch.letterbox = false;
  PoseNetwork stretched(stretch);
  const PafDecoder::Result a = network.Estimate(image);
  const PafDecoder::Result b = stretched.Estimate(image);
  ASSERT_EQ(a.people.size(), 1u);
  ASSERT_EQ(b.people.size(), 1u);
  int compared = 0;
  for (int j = 0; j < kNumCoco18; ++j) {
    if (!a.people[0].keypoints[j].IsPresent() || !b.people[0].keypoints[j].IsPresent()) continue;
    EXPECT_LT((a.people[0].keypoints[j].p - b.people[0].keypoints[j].p).norm(), 8.0) << j;
    ++compared;
  }
  EXPECT_GE(compared, 15);
}

// What the photos show (looked at): p1 one footballer, p2 two seated men,
// p3 three astronauts (hips at the bottom edge), all facing the camera, so
// a person's right side is on the image's left.
void CheckPhoto(PoseNetwork* network, const std::string& name, int expected_people) {
  const PafDecoder::Result r = network->EstimateFile(testing::SharedData("images/" + name));
  std::printf("%s: %s\n", name.c_str(), r.BriefReport().c_str());
  ASSERT_EQ(static_cast<int>(r.people.size()), expected_people) << name;
  for (std::size_t i = 0; i < r.people.size(); ++i) {
    const Skeleton2D& s = r.people[i];
    std::printf("  person %zu: %d keypoints", i, s.NumPresent());
    for (int j = 0; j < kNumCoco18; ++j) {
      const Keypoint2D& k = s.keypoints[j];
      if (k.IsPresent()) {
        std::printf(" %s(%.0f,%.0f)",
                    std::string(ToString(static_cast<Coco18>(j))).c_str(),
                    k.p.x(),
                    k.p.y());
      }
    }
    std::printf("\n");
    EXPECT_GE(s.NumPresent(), 12) << name << " person " << i;
    // Head above hips (y grows downwards).
    for (Coco18 hip : {Coco18::kRHip, Coco18::kLHip}) {
      if (!s.IsPresent(hip)) continue;
      for (Coco18 head : {Coco18::kNose, Coco18::kNeck, Coco18::kREye, Coco18::kLEye}) {
        if (s.IsPresent(head)) {
          EXPECT_LT(s[head].p.y(), s[hip].p.y()) << name << " " << i;
        }
      }
    }
    // Left/right not swapped: facing the camera, right parts on the left.
    int pairs = 0;
    for (auto [r_part, l_part] : {std::pair{Coco18::kRShoulder, Coco18::kLShoulder},
                                  std::pair{Coco18::kREye, Coco18::kLEye},
                                  std::pair{Coco18::kREar, Coco18::kLEar},
                                  std::pair{Coco18::kRHip, Coco18::kLHip}}) {
      if (!s.IsPresent(r_part) || !s.IsPresent(l_part)) continue;
      EXPECT_LT(s[r_part].p.x(), s[l_part].p.x())
          << name << " person " << i << " " << ToString(r_part);
      ++pairs;
    }
    EXPECT_GE(pairs, 2) << name << " person " << i;
    // Inside the photo (the letterbox is undone).
    for (const Keypoint2D& k : s.keypoints) {
      if (!k.IsPresent()) continue;
      EXPECT_GE(k.p.x(), -1.0);
      EXPECT_GE(k.p.y(), -1.0);
    }
  }
}

TEST_F(PoseNetworkOnPhotos, SamplePhotosGiveOneTwoAndThreePeople) {
  EXPECT_EQ(network_->format(), ModelFormat::kTensorflow);
  EXPECT_DOUBLE_EQ(network_->stride_px(), 8.0);
  CheckPhoto(network_, "p1.jpg", 1);
  CheckPhoto(network_, "p2.jpg", 2);
  CheckPhoto(network_, "p3.jpg", 3);
}

TEST_F(PoseNetworkOnPhotos, ImageAndFileGiveTheSamePeople) {
  PoseNetwork& network = *network_;
  const std::string path = testing::SharedData("images/p2.jpg");
  const PafDecoder::Result a = network.EstimateFile(path);
  const PafDecoder::Result b = network.Estimate(PoseNetwork::ReadImage(path));
  ASSERT_EQ(a.people.size(), b.people.size());
  for (std::size_t i = 0; i < a.people.size(); ++i) EXPECT_EQ(a.people[i], b.people[i]);
}

}  // namespace
}  // namespace bcm::perception
