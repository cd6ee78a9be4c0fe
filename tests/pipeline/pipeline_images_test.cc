// Camera images through the pipeline (Pipeline::AddImage, image_skeletons.h)
// on the real pose network and the sample photos: the people of each photo
// (p1 one footballer, p2 two seated men, p3 three astronauts, as
// pose_cli_test and network_test expect) arrive as the camera frame the
// pipeline passes on and as SLAMMOT's skeletons; the rate limit skips and
// counts; bad input is refused with the pipeline unchanged. Skipped, with
// the path named, when the shared model or photos are absent.
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/perception/pose/network.h"
#include "bcm/pipeline/image_skeletons.h"
#include "bcm/pipeline/pipeline.h"

#include "pipeline_testing.h"
#include "testing/image_pipeline.h"
#include "testing/test_data.h"

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;
using AddResult = Pipeline::AddResult;

using testing::AddRoomSensors;

est::LogHeader HeaderFor(const Image& photo) {
  return testing::HeaderWithCamera(photo.width(), photo.height());
}
Pipeline::Options OptionsWith(std::optional<ImageSkeletons::Options> image) {
  return testing::RoomOptions(std::move(image));
}
ImageSkeletons::Options ImageOptions(double max_rate_hz) {
  return testing::SharedImageOptions(max_rate_hz);
}
void AddSensors(Pipeline* p, double t_s) {
  const auto [odometry, scan] = AddRoomSensors(p, t_s);
  ASSERT_EQ(odometry, AddResult::kAccepted);
  ASSERT_EQ(scan, AddResult::kAccepted);
}

// The first of the model and the photos that is missing, or "".
std::string MissingData() {
  for (const std::string& p : {testing::PoseModelPath(),
                               testing::SharedData("images/p1.jpg"),
                               testing::SharedData("images/p2.jpg"),
                               testing::SharedData("images/p3.jpg")}) {
    if (!std::filesystem::exists(p)) return p;
  }
  return "";
}

#define SKIP_WITHOUT_SHARED_DATA()                                           \
  do {                                                                       \
    const std::string missing = MissingData();                               \
    if (!missing.empty()) GTEST_SKIP() << "shared data absent: " << missing; \
  } while (false)

const Image& Photo(const std::string& name) {
  static std::map<std::string, Image> photos;
  auto it = photos.find(name);
  if (it == photos.end())
    it = photos
             .emplace(name,
                      perception::PoseNetwork::ReadImage(testing::SharedData("images/" + name)))
             .first;
  return it->second;
}

perception::BodyModel Model() { return testing::RandomBodyModel(); }

// Two processed images and one skipped between them; the photo's people
// arrive in the frame handed on and, after the reorder buffer, in SLAMMOT.
void ExpectPeople(const std::string& name, std::size_t expected) {
  SCOPED_TRACE(name);
  const Image& photo = Photo(name);
  Pipeline p(HeaderFor(photo), OptionsWith(ImageOptions(5.0)), Model());
  AddSensors(&p, 0.0);
  AddSensors(&p, 0.1);
  ASSERT_EQ(p.AddImage(0.1, photo), AddResult::kAccepted);
  ASSERT_TRUE(p.last_image_frame().has_value());
  EXPECT_EQ(p.last_image_frame()->t, 0.1);
  ASSERT_EQ(p.last_image_frame()->people.size(), expected);
  for (const perception::Skeleton2D& s : p.last_image_frame()->people) {
    EXPECT_GE(s.NumPresent(), 12);
    for (const perception::Keypoint2D& k : s.keypoints) {
      if (!k.IsPresent()) continue;
      // In the photo's pixels, not the network input's (432 x 368).
      EXPECT_GE(k.p.x(), -1.0);
      EXPECT_LE(k.p.x(), photo.width());
      EXPECT_GE(k.p.y(), -1.0);
      EXPECT_LE(k.p.y(), photo.height());
    }
  }
  EXPECT_EQ(p.AddImage(0.15, photo), AddResult::kSkippedByRate);
  AddSensors(&p, 0.2);
  EXPECT_EQ(p.AddImage(0.3, photo), AddResult::kAccepted);
  EXPECT_EQ(p.last_image_frame()->t, 0.3);
  p.Flush();
  const Pipeline::Summary& s = p.summary();
  EXPECT_EQ(s.images, 2u);
  EXPECT_EQ(s.images_skipped_by_rate, 1u);
  EXPECT_EQ(s.camera_frames, 2u);
  EXPECT_GT(s.pose.wall_s, 0.0);
  EXPECT_NE(s.BriefReport().find("2 images through the pose network, 1 skipped"), std::string::npos)
      << s.BriefReport();
  // What the pipeline passed on: SLAMMOT saw both frames' skeletons.
  EXPECT_EQ(p.slammot().summary().camera_frames, 2u);
  EXPECT_EQ(p.slammot().summary().skeletons, 2 * expected);
}

TEST(PipelineImages, ThePhotosPeopleArriveAsSkeletons) {
  SKIP_WITHOUT_SHARED_DATA();
  ExpectPeople("p1.jpg", 1);
  ExpectPeople("p2.jpg", 2);
  ExpectPeople("p3.jpg", 3);
}

TEST(PipelineImages, TheRateLimitSkipsFramesCloserThanItsPeriod) {
  SKIP_WITHOUT_SHARED_DATA();
  const Image& photo = Photo("p1.jpg");
  ImageSkeletons skeletons(ImageOptions(2.0));
  // Period 0.5 s: 0.1 runs, 0.2 and 0.35 are too close, 0.6 runs (0.5 s
  // later), 0.61 is too close, 1.1 runs.
  const double times[] = {0.1, 0.2, 0.35, 0.6, 0.61, 1.1};
  const bool run[] = {true, false, false, true, false, true};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(skeletons.Due(times[i]), run[i]) << times[i];
    const std::optional<est::CameraRecord> f = skeletons.Process(times[i], photo);
    EXPECT_EQ(f.has_value(), run[i]) << times[i];
    if (f) {
      EXPECT_EQ(f->people.size(), 1u);
    }
  }
  EXPECT_EQ(skeletons.summary().processed, 3u);
  EXPECT_EQ(skeletons.summary().skipped_by_rate, 3u);
  EXPECT_EQ(skeletons.summary().people, 3u);
  EXPECT_EQ(skeletons.last_processed_s(), 1.1);

  // A camera at exactly the rate loses no frame to its time stamps'
  // rounding (0.3 - 0.2 < 0.1 in doubles).
  ImageSkeletons at_rate(ImageOptions(10.0));
  for (double t : {0.1, 0.2, 0.3}) EXPECT_TRUE(at_rate.Process(t, photo).has_value()) << t;
  // +infinity: every frame, equal times too.
  ImageSkeletons every(ImageOptions(std::numeric_limits<double>::infinity()));
  for (double t : {0.1, 0.1, 0.1001}) EXPECT_TRUE(every.Process(t, photo).has_value()) << t;
  EXPECT_EQ(every.summary().skipped_by_rate, 0u);
}

// The InputError of `call`, its message holding `needle`.
template <typename F>
void ExpectInputError(F call, const std::string& needle) {
  try {
    call();
    ADD_FAILURE() << "no InputError; expected one naming '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

void ExpectNoImageTaken(const Pipeline& p) {
  EXPECT_EQ(p.summary().images, 0u);
  EXPECT_EQ(p.summary().images_skipped_by_rate, 0u);
  EXPECT_EQ(p.summary().camera_frames, 0u);
  EXPECT_EQ(p.summary().pose.cpu_s, 0.0);
  EXPECT_FALSE(p.last_image_frame().has_value());
}

TEST(PipelineImages, BadImagesAreRefusedAndThePipelineUnchanged) {
  SKIP_WITHOUT_SHARED_DATA();
  const Image& photo = Photo("p1.jpg");
  const est::LogHeader header = HeaderFor(photo);
  Pipeline p(header, OptionsWith(ImageOptions(5.0)), Model());
  ExpectInputError([&] { (void)p.AddImage(0.0, photo); }, "before any odometry");
  AddSensors(&p, 0.0);
  const std::string w = std::to_string(photo.width()), h = std::to_string(photo.height());
  ExpectInputError([&] { (void)p.AddImage(0.0, Image(photo.width() + 1, photo.height())); },
                   std::to_string(photo.width() + 1) + " x " + h +
                       " pixels, the camera set-up's is " + w + " x " + h +
                       " (LogHeader::camera width_px x height_px");
  ExpectInputError([&] { (void)p.AddImage(0.0, Image(photo.width(), photo.height() - 1)); },
                   w + " x " + std::to_string(photo.height() - 1) + " pixels");
  ExpectInputError([&] { (void)p.AddImage(0.0, Image()); }, "0 x 0 pixels");
  ExpectInputError([&] { (void)p.AddImage(std::nan(""), photo); }, "time is not finite");
  ExpectNoImageTaken(p);

  // Time going back, and late: refused or counted before the network runs.
  AddSensors(&p, 0.1);
  ASSERT_EQ(p.AddImage(0.1, photo), AddResult::kAccepted);
  const Pipeline::Summary before = p.summary();
  ExpectInputError([&] { (void)p.AddImage(0.05, photo); }, "goes back");
  AddSensors(&p, 0.6);
  AddSensors(&p, 1.0);  // releases everything up to 0.9 s: the 0.6 s scan last
  const std::size_t late = p.summary().late;
  EXPECT_EQ(p.AddImage(0.5, photo), AddResult::kLate);
  EXPECT_EQ(p.summary().late, late + 1);
  EXPECT_EQ(p.summary().images, before.images);
  EXPECT_EQ(p.summary().pose.cpu_s, before.pose.cpu_s);
  EXPECT_EQ(p.last_image_frame()->t, 0.1);

  // No image options; no camera.
  Pipeline no_images(header, OptionsWith(std::nullopt), Model());
  AddSensors(&no_images, 0.0);
  ExpectInputError([&] { (void)no_images.AddImage(0.0, photo); }, "Options::image is unset");
  ExpectNoImageTaken(no_images);
  est::LogHeader no_camera = header;
  no_camera.camera.reset();
  Pipeline blind(no_camera, OptionsWith(ImageOptions(5.0)), Model());
  AddSensors(&blind, 0.0);
  ExpectInputError([&] { (void)blind.AddImage(0.0, photo); }, "the sensor set-up has no camera");
  ExpectNoImageTaken(blind);

  // Lenient: skipped and counted, the first message kept.
  Pipeline::Options lenient_options = OptionsWith(ImageOptions(5.0));
  lenient_options.lenient = true;
  Pipeline lenient(header, lenient_options, Model());
  AddSensors(&lenient, 0.0);
  EXPECT_EQ(lenient.AddImage(0.0, Image(8, 8)), AddResult::kSkipped);
  EXPECT_EQ(lenient.summary().skipped, 1u);
  EXPECT_NE(lenient.summary().first_skip.find("8 x 8 pixels"), std::string::npos)
      << lenient.summary().first_skip;
  ExpectNoImageTaken(lenient);
}

TEST(PipelineImages, ImageOptionsAreChecked) {
  std::string why;
  EXPECT_TRUE(OptionsWith(ImageOptions(5.0)).IsValid(&why)) << why;
  EXPECT_TRUE(OptionsWith(std::nullopt).IsValid(&why)) << why;
  for (double bad : {0.0, -1.0, std::nan("")}) {
    EXPECT_FALSE(OptionsWith(ImageOptions(bad)).IsValid(&why)) << bad;
    EXPECT_NE(why.find("image.max_rate_hz"), std::string::npos) << why;
  }
  ImageSkeletons::Options no_model = ImageOptions(5.0);
  no_model.network.model_path = "";
  EXPECT_FALSE(OptionsWith(no_model).IsValid(&why));
  EXPECT_NE(why.find("image.network.model_path"), std::string::npos) << why;
  EXPECT_THROW(ImageSkeletons{ImageOptions(0.0)}, std::invalid_argument);
}

TEST(PipelineImages, ImageSkeletonsRefusesBadFramesUnchanged) {
  SKIP_WITHOUT_SHARED_DATA();
  ImageSkeletons skeletons(ImageOptions(5.0));
  const Image& photo = Photo("p1.jpg");
  ExpectInputError([&] { (void)skeletons.Process(0.0, Image()); }, "the image is empty");
  ExpectInputError([&] { (void)skeletons.Process(std::nan(""), photo); }, "not finite");
  ASSERT_TRUE(skeletons.Process(1.0, photo).has_value());
  ExpectInputError([&] { (void)skeletons.Process(0.5, photo); }, "goes back");
  EXPECT_EQ(skeletons.summary().processed, 1u);
  EXPECT_EQ(skeletons.summary().skipped_by_rate, 0u);
  EXPECT_EQ(skeletons.last_processed_s(), 1.0);
}

}  // namespace
}  // namespace bcm::pipeline
