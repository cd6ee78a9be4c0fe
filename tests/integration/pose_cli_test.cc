// `bcm pose` end to end on the real network and the sample photos: the
// OpenPose JSON of p3.jpg on stdout (three people), folders of images and
// a video to JSON files and drawings, exit code 2 with a message naming
// the path for bad input, and the default model's search ($BCM_DATA_DIR
// first, the error listing every place looked at).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bcm/core/image.h"
#include "bcm/perception/pose/network.h"
#include "bcm/perception/pose/openpose_json.h"
#include "bcm/perception/skeleton.h"

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

namespace fs = std::filesystem;
using perception::Coco18;
using perception::Skeleton2D;

using testing::ToolRun;

// Runs `bcm <args>` (args already shell-quoted where needed).
ToolRun RunTool(const std::string& args) { return testing::RunTool(BCM_TOOL_PATH, args); }

std::string Quote(const std::string& s) { return "'" + s + "'"; }

// Head above the hips and the person's right on the image's left (people
// facing the camera), where the keypoints are present.
void ExpectAnatomicallyConsistent(const Skeleton2D& s, int index) {
  const auto& nose = s[Coco18::kNose];
  const auto& neck = s[Coco18::kNeck];
  for (Coco18 hip : {Coco18::kRHip, Coco18::kLHip}) {
    if (s.IsPresent(hip) && neck.IsPresent()) {
      EXPECT_LT(neck.p.y(), s[hip].p.y()) << "person " << index;
    }
    if (s.IsPresent(hip) && nose.IsPresent()) {
      EXPECT_LT(nose.p.y(), s[hip].p.y()) << "person " << index;
    }
  }
  if (s.IsPresent(Coco18::kRShoulder) && s.IsPresent(Coco18::kLShoulder)) {
    EXPECT_LT(s[Coco18::kRShoulder].p.x(), s[Coco18::kLShoulder].p.x()) << "person " << index;
  }
}

TEST(PoseCli, P3JsonOnStdoutHoldsThreePeople) {
  const ToolRun run =
      RunTool("pose --image " + Quote(testing::SharedData("images/p3.jpg")) + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const perception::OpenPoseFrame frame = perception::ParseOpenPoseJson(run.out, "stdout");
  ASSERT_EQ(frame.people.size(), 3u) << run.out;
  for (size_t i = 0; i < frame.people.size(); ++i) {
    EXPECT_GE(frame.people[i].NumPresent(), 12) << "person " << i;
    ExpectAnatomicallyConsistent(frame.people[i], static_cast<int>(i));
  }
  EXPECT_EQ(run.out.front(), '{');  // nothing but the JSON (the parser rejects trailing text)
}

TEST(PoseCli, Body25LayoutWritesTwentyFiveKeypoints) {
  const ToolRun run = RunTool("pose --image " + Quote(testing::SharedData("images/p1.jpg")) +
                              " --json --layout body25");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const perception::OpenPoseFrame frame = perception::ParseOpenPoseJson(run.out, "stdout");
  EXPECT_EQ(frame.layout, perception::KeypointLayout::kBody25);
  EXPECT_EQ(frame.people.size(), 1u);
}

TEST(PoseCli, BadInputExitsTwoNamingThePath) {
  const std::string dir = testing::TempDir();
  auto expect_error = [](const std::string& args, const std::string& needle) {
    const ToolRun run = RunTool(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_EQ(run.err.rfind("error: ", 0), 0u) << run.err;
    EXPECT_NE(run.err.find(needle), std::string::npos) << run.err;
    EXPECT_TRUE(run.out.empty()) << run.out;
  };
  expect_error("pose --image " + Quote(dir + "/missing.jpg") + " --json",
               dir + "/missing.jpg' does not exist");
  expect_error("pose --image " + Quote(dir) + " --json", dir + "' is not a file");
  const std::string text = testing::WriteTempFile("notes.jpg", "not a picture\n");
  expect_error("pose --image " + Quote(text) + " --json", text + "' is not an image");
  expect_error("pose --image " + Quote(testing::SharedData("images/p1.jpg")) + " --model " +
                   Quote(dir + "/none.pb"),
               dir + "/none.pb' does not exist");
  expect_error("pose --images " + Quote(dir + "/nowhere") + " --out " + Quote(dir + "/o"),
               dir + "/nowhere' does not exist");
  expect_error("pose --video " + Quote(dir + "/none.avi") + " --out " + Quote(dir + "/o"),
               dir + "/none.avi' does not exist");
  expect_error("pose --images " + Quote(dir), "need --out");
  expect_error("pose --json", "exactly one of");
  expect_error("pose --images " + Quote(dir) + " --json --out " + Quote(dir + "/o"),
               "--json prints one image");
}

// Sets an environment variable for one scope, then restores it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

constexpr const char* kModel = "models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb";

TEST(PoseCli, ModelInBcmDataDirComesFirst) {
  const std::string data = testing::TempDir() + "/data";
  fs::create_directories(data + "/models/pose");
  std::ofstream(data + "/" + kModel) << "not a network\n";
  const std::string image = testing::SharedData("images/p1.jpg");
  const ScopedEnv env("BCM_DATA_DIR", data);
  const ToolRun run = RunTool("pose --image " + Quote(image) + " --json");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("cannot load '" + data + "/" + kModel + "'"), std::string::npos)
      << run.err;
}

TEST(PoseCli, EmptyBcmDataDirFallsThroughToTheSharedModel) {
  const std::string image = testing::SharedData("images/p1.jpg");
  const ScopedEnv env("BCM_DATA_DIR", testing::TempDir());
  const ToolRun run = RunTool("pose --image " + Quote(image) + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(perception::ParseOpenPoseJson(run.out, "stdout").people.size(), 1u);
}

// A copy of the binary outside the build tree looks in $BCM_DATA_DIR, the
// install beside it and $BCM_SHARED_DIR only, and names each place.
TEST(PoseCli, MissingModelErrorListsEveryPlace) {
  const std::string root = testing::TempDir();
  fs::create_directories(root + "/bin");
  fs::copy_file(BCM_TOOL_PATH, root + "/bin/bcm");
  const std::string image = testing::SharedData("images/p1.jpg");
  const ScopedEnv data("BCM_DATA_DIR", root + "/data");
  const ScopedEnv shared("BCM_SHARED_DIR", root + "/shared");
  const ToolRun run = testing::RunTool(root + "/bin/bcm", "pose --image " + Quote(image));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  size_t at = 0;
  for (const std::string& line : {
           std::string("error: pose: no pose model (") + kModel + ") found",
           "1. $BCM_DATA_DIR: " + root + "/data/" + kModel + " (missing)",
           "2. the install: " + root + "/share/bcm/" + kModel + " (missing)",
           "3. $BCM_SHARED_DIR: " + root + "/shared/" + kModel + " (missing)",
           std::string("give --model FILE"),
       }) {
    const size_t found = run.err.find(line, at);
    ASSERT_NE(found, std::string::npos) << line << "\nin\n" << run.err;
    at = found + line.size();
  }
  EXPECT_EQ(run.err.find("source tree"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
}

TEST(PoseCli, DrawsTheSkeletonOntoTheImage) {
  const std::string dir = testing::TempDir();
  const std::string image_path = testing::SharedData("images/p1.jpg");
  const ToolRun run = RunTool("pose --image " + Quote(image_path) + " --out " +
                              Quote(dir + "/json") + " --draw " + Quote(dir + "/p1_pose.png"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("1 person"), std::string::npos) << run.out;
  const perception::OpenPoseFrame frame =
      perception::ReadOpenPoseJson(dir + "/json/p1_keypoints.json");
  ASSERT_EQ(frame.people.size(), 1u);
  const Image original = perception::PoseNetwork::ReadImage(image_path);
  const Image drawn = ReadPng(dir + "/p1_pose.png");
  ASSERT_EQ(drawn.width(), original.width());
  ASSERT_EQ(drawn.height(), original.height());
  const Skeleton2D& person = frame.people[0];
  ASSERT_TRUE(person.IsPresent(Coco18::kNeck));
  const Eigen::Vector2d neck = person[Coco18::kNeck].p;
  EXPECT_EQ(
      drawn.At(static_cast<int>(std::lround(neck.x())), static_cast<int>(std::lround(neck.y()))),
      (Rgb{255, 255, 255}));  // the neck's dot
  int changed = 0;
  for (int y = 0; y < drawn.height(); ++y) {
    for (int x = 0; x < drawn.width(); ++x) changed += drawn.At(x, y) != original.At(x, y);
  }
  EXPECT_GT(changed, 1000);
  EXPECT_LT(changed, drawn.width() * drawn.height() / 10);
}

TEST(PoseCli, ImagesFolderGivesOneJsonAndOneDrawingPerImage) {
  const std::string dir = testing::TempDir();
  fs::create_directories(dir + "/in");
  fs::copy_file(testing::SharedData("images/p1.jpg"), dir + "/in/a_p1.jpg");
  fs::copy_file(testing::SharedData("images/p2.jpg"), dir + "/in/b_p2.jpg");
  std::ofstream(dir + "/in/README.txt") << "not an image\n";
  const ToolRun run =
      RunTool("pose --images " + Quote(dir + "/in") + " --out " + Quote(dir + "/json") +
              " --draw " + Quote(dir + "/png") + " --progress-every 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("pose: frame 2/2"), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("skipped:   1"), std::string::npos) << run.out;
  const auto files = perception::ReadOpenPoseFolder(dir + "/json");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0].path).filename(), "a_p1_keypoints.json");
  EXPECT_EQ(files[0].frame.people.size(), 1u);
  EXPECT_EQ(files[1].frame.people.size(), 2u);
  EXPECT_EQ(ReadPng(dir + "/png/b_p2_pose.png").width(),
            perception::PoseNetwork::ReadImage(testing::SharedData("images/p2.jpg")).width());
}

TEST(PoseCli, VideoGivesOneJsonPerFrameInOpenPoseNaming) {
  const std::string dir = testing::TempDir();
  const std::string video = dir + "/walk.avi";
  const cv::Mat p3 = cv::imread(testing::SharedData("images/p3.jpg"));
  ASSERT_FALSE(p3.empty());
  {
    cv::Mat mirrored;
    cv::flip(p3, mirrored, 1);
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, p3.size());
    ASSERT_TRUE(writer.isOpened());
    writer.write(p3);
    writer.write(mirrored);
    writer.release();
  }
  const ToolRun run = RunTool("pose --video " + Quote(video) + " --out " + Quote(dir + "/json") +
                              " --progress-every 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("pose: frame 2/2"), std::string::npos) << run.err;
  const auto files = perception::ReadOpenPoseFolder(dir + "/json");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0].path).filename(), "walk_000000000000_keypoints.json");
  EXPECT_EQ(fs::path(files[1].path).filename(), "walk_000000000001_keypoints.json");
  ASSERT_EQ(files[0].frame.people.size(), 3u);
  ASSERT_EQ(files[1].frame.people.size(), 3u);
  // The second frame is the first mirrored: the necks' x mirror too.
  std::vector<double> x0, x1;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(files[0].frame.people[i].IsPresent(Coco18::kNeck));
    ASSERT_TRUE(files[1].frame.people[i].IsPresent(Coco18::kNeck));
    x0.push_back(files[0].frame.people[i][Coco18::kNeck].p.x());
    x1.push_back(p3.cols - 1 - files[1].frame.people[i][Coco18::kNeck].p.x());
  }
  std::sort(x0.begin(), x0.end());
  std::sort(x1.begin(), x1.end());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(x0[i], x1[i], 12.0) << "neck " << i;
}

}  // namespace
}  // namespace bcm
