#include "bcm/simulation/camera_model.h"

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/simulation/body_model.h"

namespace bcm::simulation {
namespace {

using estimation::CameraRecord;
using estimation::CameraSetup;
using estimation::Pose2;
using perception::Coco18;
using perception::Skeleton2D;

CameraModel::Options Ideal() {
  CameraModel::Options o;
  o.pixel_noise_sd_px = 0.0;
  o.miss_probability = 0.0;
  o.confidence_sd = 0.0;
  return o;
}

// A standing person at (x, y) facing heading_rad.
PersonInView Person(int id, double x, double y, double heading_rad, double phase_s = 0.0) {
  BodyState state;
  state.phase_s = phase_s;
  return PersonInView{id, Pose2(x, y, heading_rad), PoseBody(BodyShape(), state)};
}

const Eigen::Vector2d& Px(const Skeleton2D& s, Coco18 k) { return s[k].p; }

TEST(CameraModelOptions, DefaultsValidAndEachBadFieldRejected) {
  std::string why;
  EXPECT_TRUE(CameraModel::Options().IsValid(&why)) << why;
  struct Bad {
    std::function<void(CameraModel::Options&)> set;
    std::string field;
  };
  const std::vector<Bad> bad = {
      {[](CameraModel::Options& o) { o.pixel_noise_sd_px = -1.0; }, "pixel_noise_sd_px"},
      {[](CameraModel::Options& o) { o.miss_probability = 1.0; }, "miss_probability"},
      {[](CameraModel::Options& o) { o.min_distance_m = -0.1; }, "min_distance_m"},
      {[](CameraModel::Options& o) { o.max_distance_m = 0.4; }, "max_distance_m"},
      {[](CameraModel::Options& o) { o.confidence_near = 0.0; }, "confidence_near"},
      {[](CameraModel::Options& o) { o.confidence_far = 1.5; }, "confidence_far"},
      {[](CameraModel::Options& o) { o.confidence_sd = std::nan(""); }, "confidence_sd"},
      {[](CameraModel::Options& o) { o.person_radius_m = 0.0; }, "person_radius_m"},
      {[](CameraModel::Options& o) { o.min_keypoints = 19; }, "min_keypoints"},
  };
  for (const Bad& b : bad) {
    CameraModel::Options o;
    b.set(o);
    why.clear();
    EXPECT_FALSE(o.IsValid(&why)) << b.field;
    EXPECT_EQ(why.rfind(b.field + " = ", 0), 0u) << why;
    EXPECT_THROW(CameraModel(CameraSetup(), o), std::invalid_argument) << b.field;
  }
  CameraSetup setup;
  setup.fx_px = 0.0;
  try {
    CameraModel camera(setup);
    ADD_FAILURE() << "accepted fx_px = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fx_px = 0"), std::string::npos) << e.what();
  }
  setup = CameraSetup();
  setup.width_px = 0;
  EXPECT_THROW(CameraModel camera(setup), std::invalid_argument);
}

TEST(CameraModel, ProjectsThePinholeModel) {
  const CameraModel camera(CameraSetup(), Ideal());
  // Straight ahead at the camera's height: the principal point.
  const Eigen::Vector3d ahead = camera.MapToCamera(Pose2(), {4.0, 0.0, 0.8});
  EXPECT_NEAR((ahead - Eigen::Vector3d(0.0, 0.0, 4.0)).norm(), 0.0, 1e-12);
  Eigen::Vector2d px;
  ASSERT_TRUE(camera.Project(ahead, &px));
  EXPECT_NEAR(px.x(), 319.5, 1e-12);
  EXPECT_NEAR(px.y(), 239.5, 1e-12);
  // Left of the robot is the image's left (x right = -y left); up is -y.
  const Eigen::Vector3d left_up = camera.MapToCamera(Pose2(), {2.0, 0.5, 1.3});
  EXPECT_NEAR((left_up - Eigen::Vector3d(-0.5, -0.5, 2.0)).norm(), 0.0, 1e-12);
  ASSERT_TRUE(camera.Project(left_up, &px));
  EXPECT_NEAR(px.x(), 319.5 - 525.0 * 0.25, 1e-9);
  EXPECT_NEAR(px.y(), 239.5 - 525.0 * 0.25, 1e-9);
  // Behind the camera or outside the image: not projected.
  EXPECT_FALSE(camera.Project(camera.MapToCamera(Pose2(), {-2.0, 0.0, 0.8}), &px));
  EXPECT_FALSE(camera.Project(camera.MapToCamera(Pose2(), {1.0, 3.0, 0.8}), &px));
  // The robot's pose and the camera's mounting yaw compose.
  CameraSetup side;
  side.T_base_camera = Pose2(0.1, 0.0, M_PI / 2);
  const CameraModel side_camera(side, Ideal());
  const Eigen::Vector3d p = side_camera.MapToCamera(Pose2(1.0, 1.0, M_PI / 2), {-2.0, 1.1, 0.8});
  EXPECT_NEAR((p - Eigen::Vector3d(0.0, 0.0, 3.0)).norm(), 0.0, 1e-12);
}

TEST(CameraModel, PersonStraightAheadProjectsCentredAndUpright) {
  const CameraModel camera(CameraSetup(), Ideal());
  std::mt19937_64 rng(1);
  const PersonInView person = Person(4, 3.0, 0.0, M_PI);  // facing the camera
  std::vector<int> ids;
  const CameraRecord record = camera.Render(2.0, Pose2(), {person}, Scene(), rng, &ids);
  EXPECT_EQ(record.t, 2.0);
  ASSERT_EQ(record.people.size(), 1u);
  ASSERT_EQ(ids, std::vector<int>{4});
  const Skeleton2D& s = record.people[0];
  EXPECT_NO_THROW(perception::ValidateSkeleton(s, "rendered"));
  EXPECT_GE(s.NumPresent(), 16);
  for (Coco18 k : {Coco18::kNose,
                   Coco18::kNeck,
                   Coco18::kRShoulder,
                   Coco18::kLShoulder,
                   Coco18::kRHip,
                   Coco18::kLHip,
                   Coco18::kRAnkle,
                   Coco18::kLAnkle}) {
    ASSERT_TRUE(s.IsPresent(k)) << perception::ToString(k);
  }
  // Hips centred (the pelvis is on the optical axis), the neck within the sway.
  EXPECT_NEAR(0.5 * (Px(s, Coco18::kRHip).x() + Px(s, Coco18::kLHip).x()), 319.5, 1e-9);
  EXPECT_NEAR(Px(s, Coco18::kNeck).x(), 319.5, 3.0);
  // Head above the ankles; the person's left shoulder on the image's right.
  EXPECT_LT(Px(s, Coco18::kNose).y(), Px(s, Coco18::kNeck).y());
  EXPECT_LT(Px(s, Coco18::kNeck).y(), Px(s, Coco18::kRHip).y());
  EXPECT_LT(Px(s, Coco18::kRHip).y(), Px(s, Coco18::kRAnkle).y());
  EXPECT_GT(Px(s, Coco18::kLShoulder).x(), Px(s, Coco18::kRShoulder).x());
  // Exactly the pinhole projection of the joint: the person frame is
  // rotated by pi, so p_map = (3 - x, -y, z).
  const Eigen::Vector3d& neck = person.joints_person[static_cast<int>(Coco18::kNeck)];
  const double depth = 3.0 - neck.x();
  EXPECT_NEAR(Px(s, Coco18::kNeck).x(), 525.0 * neck.y() / depth + 319.5, 1e-9);
  EXPECT_NEAR(Px(s, Coco18::kNeck).y(), 525.0 * (0.8 - neck.z()) / depth + 239.5, 1e-9);
  // Confidence at 3 m on the linear fall-off.
  const CameraModel::Options o = Ideal();
  const double expected = o.confidence_near + (3.0 - o.min_distance_m) /
                                                  (o.max_distance_m - o.min_distance_m) *
                                                  (o.confidence_far - o.confidence_near);
  EXPECT_NEAR(s[Coco18::kNeck].confidence, expected, 1e-12);
}

TEST(CameraModel, SeenFromBehindHidesTheFaceAndMirrorsTheSides) {
  const CameraModel camera(CameraSetup(), Ideal());
  std::mt19937_64 rng(1);
  const CameraRecord record =
      camera.Render(0.0, Pose2(), {Person(1, 3.0, 0.0, 0.0)}, Scene(), rng);  // facing away
  ASSERT_EQ(record.people.size(), 1u);
  const Skeleton2D& s = record.people[0];
  EXPECT_FALSE(s.IsPresent(Coco18::kNose));
  EXPECT_FALSE(s.IsPresent(Coco18::kREye));
  EXPECT_FALSE(s.IsPresent(Coco18::kLEye));
  EXPECT_LT(Px(s, Coco18::kLShoulder).x(), Px(s, Coco18::kRShoulder).x());
  // In profile (facing the robot's left), the right ear is on the far side.
  const CameraRecord profile =
      camera.Render(0.0, Pose2(), {Person(1, 3.0, 0.0, M_PI / 2)}, Scene(), rng);
  ASSERT_EQ(profile.people.size(), 1u);
  EXPECT_FALSE(profile.people[0].IsPresent(Coco18::kREar));
  EXPECT_TRUE(profile.people[0].IsPresent(Coco18::kLEar));
  EXPECT_TRUE(profile.people[0].IsPresent(Coco18::kNose));
}

TEST(CameraModel, ASeatedPersonAppearsLowerThanAStandingOne) {
  const CameraModel camera(CameraSetup(), Ideal());
  std::mt19937_64 rng(1);
  BodyState sit;
  sit.body = perception::BodyBehavior::kSit;
  const PersonInView seated{1, Pose2(3.0, 0.5, M_PI), PoseBody(BodyShape(), sit)};
  const CameraRecord r =
      camera.Render(0.0, Pose2(), {seated, Person(2, 3.0, -0.5, M_PI)}, Scene(), rng);
  ASSERT_EQ(r.people.size(), 2u);
  // Image y grows downwards: the seated neck and hips are lower (larger y).
  EXPECT_GT(Px(r.people[0], Coco18::kNeck).y(), Px(r.people[1], Coco18::kNeck).y() + 40.0);
  EXPECT_GT(Px(r.people[0], Coco18::kRHip).y(), Px(r.people[1], Coco18::kRHip).y() + 20.0);
}

TEST(CameraModel, FarPeopleAreSmaller) {
  const CameraModel camera(CameraSetup(), Ideal());
  std::mt19937_64 rng(1);
  const auto height_px = [&](double d) {
    const CameraRecord r = camera.Render(0.0, Pose2(), {Person(1, d, 0.0, M_PI)}, Scene(), rng);
    EXPECT_EQ(r.people.size(), 1u);
    return Px(r.people[0], Coco18::kRAnkle).y() - Px(r.people[0], Coco18::kNeck).y();
  };
  const double near = height_px(2.5), far = height_px(7.5);
  EXPECT_GT(near, far);
  EXPECT_NEAR(near / far, 3.0, 0.15);
}

TEST(CameraModel, PeopleOutsideTheRangeOrTheViewAreNotReported) {
  const CameraModel camera(CameraSetup(), Ideal());
  std::mt19937_64 rng(1);
  std::vector<int> ids = {99};
  const CameraRecord r = camera.Render(0.0,
                                       Pose2(),
                                       {Person(1, 0.3, -0.3, M_PI),  // too near, not in the way
                                        Person(2, 9.0, 0.0, M_PI),   // too far
                                        Person(3, 1.0, 4.0, M_PI),   // outside the image
                                        Person(4, -3.0, 0.0, 0.0),   // behind
                                        Person(5, 4.0, 1.0, M_PI)},  // seen
                                       Scene(),
                                       rng,
                                       &ids);
  ASSERT_EQ(r.people.size(), 1u);
  EXPECT_EQ(ids, std::vector<int>{5});
}

TEST(CameraModel, AWallBetweenHidesThePerson) {
  Scene walls;
  walls.AddSegment({1.5, -1.0}, {1.5, 1.0}, 1);
  std::mt19937_64 rng(1);
  std::vector<int> ids;
  const CameraModel camera(CameraSetup(), Ideal());
  EXPECT_TRUE(
      camera.Render(0.0, Pose2(), {Person(3, 3.0, 0.0, M_PI)}, walls, rng, &ids).people.empty());
  EXPECT_TRUE(ids.empty());
  // The person's own shapes (its legs in the world's scene) do not hide it.
  Scene own_legs;
  own_legs.AddCircle({3.0, 0.08}, 0.06, 3);
  own_legs.AddCircle({3.0, -0.08}, 0.06, 3);
  EXPECT_EQ(camera.Render(0.0, Pose2(), {Person(3, 3.0, 0.0, M_PI)}, own_legs, rng).people.size(),
            1u);
  // Without occlusion the wall does not matter.
  CameraModel::Options o = Ideal();
  o.occlusion = false;
  EXPECT_EQ(CameraModel(CameraSetup(), o)
                .Render(0.0, Pose2(), {Person(3, 3.0, 0.0, M_PI)}, walls, rng)
                .people.size(),
            1u);
}

TEST(CameraModel, ANearerPersonHidesTheOneBehind) {
  const CameraModel camera(CameraSetup(), Ideal());
  std::mt19937_64 rng(1);
  std::vector<int> ids;
  const CameraRecord r = camera.Render(
      0.0, Pose2(), {Person(8, 5.0, 0.0, M_PI), Person(2, 2.5, 0.0, M_PI)}, Scene(), rng, &ids);
  EXPECT_EQ(ids, std::vector<int>{2});
  // Side by side, both are seen, in the order given.
  const CameraRecord both = camera.Render(
      0.0, Pose2(), {Person(8, 4.0, 0.8, M_PI), Person(2, 4.0, -0.8, M_PI)}, Scene(), rng, &ids);
  EXPECT_EQ(both.people.size(), 2u);
  EXPECT_EQ(ids, (std::vector<int>{8, 2}));
  EXPECT_LT(Px(both.people[0], Coco18::kNeck).x(), Px(both.people[1], Coco18::kNeck).x());
}

TEST(CameraModel, NoiseMissesAndConfidenceAsConfigured) {
  CameraModel::Options o;
  o.pixel_noise_sd_px = 2.0;
  o.miss_probability = 0.2;
  o.self_occlusion = false;
  const CameraModel noisy(CameraSetup(), o);
  const CameraModel ideal(CameraSetup(), Ideal());
  const std::vector<PersonInView> people = {Person(1, 3.0, 0.0, M_PI)};
  std::mt19937_64 rng(77);
  const Skeleton2D truth = ideal.Render(0.0, Pose2(), people, Scene(), rng).people.at(0);
  double sum2 = 0.0;
  int n = 0, present = 0, total = 0;
  for (int k = 0; k < 400; ++k) {
    const CameraRecord r = noisy.Render(0.0, Pose2(), people, Scene(), rng);
    ASSERT_EQ(r.people.size(), 1u);
    for (int j = 0; j < perception::kNumCoco18; ++j, ++total) {
      const perception::Keypoint2D& kp = r.people[0].keypoints[j];
      if (!kp.IsPresent()) continue;
      ++present;
      sum2 += (kp.p - truth.keypoints[j].p).squaredNorm();
      n += 2;
      EXPECT_GE(kp.confidence, 0.05);
      EXPECT_LE(kp.confidence, 1.0);
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 2.0, 0.1);
  EXPECT_NEAR(static_cast<double>(present) / total, 0.8, 0.02);
  // Nearer people are detected with more confidence.
  const Skeleton2D near =
      ideal.Render(0.0, Pose2(), {Person(1, 1.5, 0, M_PI)}, Scene(), rng).people.at(0);
  const Skeleton2D far =
      ideal.Render(0.0, Pose2(), {Person(1, 7.0, 0, M_PI)}, Scene(), rng).people.at(0);
  EXPECT_GT(near[Coco18::kNeck].confidence, far[Coco18::kNeck].confidence + 0.3);
}

TEST(CameraModel, TooFewVisibleKeypointsIsNotReported) {
  CameraModel::Options o = Ideal();
  o.min_keypoints = 18;
  // Facing away: the face is hidden, so fewer than 18 keypoints are visible.
  std::mt19937_64 rng(1);
  EXPECT_TRUE(CameraModel(CameraSetup(), o)
                  .Render(0.0, Pose2(), {Person(1, 3.0, 0.0, 0.0)}, Scene(), rng)
                  .people.empty());
}

TEST(CameraModel, DeterministicForASeed) {
  const CameraModel camera{CameraSetup()};
  const std::vector<PersonInView> people = {Person(1, 3.0, 0.5, M_PI), Person(2, 5.0, -1.0, 2.0)};
  std::mt19937_64 a(9), b(9), c(10);
  const CameraRecord ra = camera.Render(1.0, Pose2(), people, Scene(), a);
  const CameraRecord rb = camera.Render(1.0, Pose2(), people, Scene(), b);
  const CameraRecord rc = camera.Render(1.0, Pose2(), people, Scene(), c);
  EXPECT_EQ(ra, rb);
  EXPECT_FALSE(ra == rc);
}

TEST(CameraModel, BadInputThrowsAndChangesNothing) {
  const CameraModel camera{CameraSetup()};
  std::mt19937_64 rng(3);
  const std::mt19937_64 before = rng;
  std::vector<int> ids = {42};
  PersonInView bad = Person(1, 3.0, 0.0, M_PI);
  bad.joints_person[static_cast<int>(Coco18::kLWrist)].z() = std::nan("");
  try {
    camera.Render(0.0, Pose2(), {Person(0, 2.0, 0.0, M_PI), bad}, Scene(), rng, &ids);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("people[1] (id 1): joint l_wrist"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(camera.Render(0.0, Pose2(), {Person(-1, 3.0, 0.0, M_PI)}, Scene(), rng, &ids),
               InputError);
  EXPECT_THROW(camera.Render(INFINITY, Pose2(), {}, Scene(), rng, &ids), InputError);
  EXPECT_THROW(camera.Render(0.0, Pose2(0, 0, std::nan("")), {}, Scene(), rng, &ids), InputError);
  EXPECT_TRUE(rng == before);
  EXPECT_EQ(ids, std::vector<int>{42});
}

}  // namespace
}  // namespace bcm::simulation
